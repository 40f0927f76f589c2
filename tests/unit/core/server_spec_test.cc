#include "core/server_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace kickoff {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

TEST(ServerSpecTest, ParsesProfile) {
  Result<ServerSpec> s = ParseServerSpec(
      json::parse(R"({"name": "rcssserver", "binary": "rcssserver",
                      "options": {"server::auto_mode": true, "server::connect_wait": 600}})"),
      "s.json");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->binary, "rcssserver");
  EXPECT_EQ(s->options.size(), 2u);
  EXPECT_TRUE(OptionIsTrue(s->options["server::auto_mode"]));
}

TEST(ServerSpecTest, RejectsMissingBinaryAndBadOptions) {
  Result<ServerSpec> s = ParseServerSpec(
      json::parse(R"({"name": "x", "options": {"port": 6000, "server::game_log_dir": "/tmp"}})"), "s.json");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("s.json: /: missing key \"binary\""));
  EXPECT_THAT(s.status().message(), HasSubstr("s.json: /options/port: option names look like"));
  EXPECT_THAT(s.status().message(),
              HasSubstr("s.json: /options/server::game_log_dir: is set by the worker"));
}

TEST(ServerSpecTest, FormatsArgsTheWayRcssserverReadsThem) {
  EXPECT_EQ(FormatServerArg("server::port", 7000), "server::port=7000");
  EXPECT_EQ(FormatServerArg("server::synch_mode", true), "server::synch_mode=true");
  // Strings are quoted: a name starting with digits is not read as an int.
  EXPECT_EQ(FormatServerArg("server::game_log_fixed_name", "20240101_12"),
            "server::game_log_fixed_name='20240101_12'");
  EXPECT_EQ(FormatServerArg("server::slow_down_factor", 1.5), "server::slow_down_factor=1.5");
}

TEST(ServerSpecTest, BooleanForms) {
  EXPECT_TRUE(OptionIsTrue(json(true)));
  EXPECT_TRUE(OptionIsTrue(json(1)));
  EXPECT_TRUE(OptionIsTrue(json("ON")));
  EXPECT_FALSE(OptionIsTrue(json("off")));
  EXPECT_FALSE(OptionIsTrue(json(0)));
}

TEST(ServerSpecTest, ShippedProfilesLoad) {
  for (const char* f : {"configs/servers/rcssserver.json", "configs/servers/minisim.json"}) {
    Result<ServerSpec> s = LoadServerSpec(testing::SourcePath(f));
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_TRUE(OptionIsTrue(s->options.at("server::auto_mode")));
    EXPECT_EQ(s->options.at("server::nr_extra_halfs"), 0);
  }
}

}  // namespace
}  // namespace kickoff
