#include "core/server_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace kickoff {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

TEST(ServerSpecTest, ParsesProfile) {
  Result<ServerSpec> s =
      ParseServerSpec(json::parse(R"({"name": "rcssserver", "binary": "rcssserver",
                      "options": {"server::auto_mode": true, "server::connect_wait": 600}})"),
                      "s.json");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->binary, "rcssserver");
  EXPECT_EQ(s->options.size(), 2u);
  EXPECT_TRUE(OptionIsTrue(s->options["server::auto_mode"]));
}

TEST(ServerSpecTest, PinCpusIsABooleanThatDefaultsToTrueAndRoundTrips) {
  Result<ServerSpec> s = ParseServerSpec(json::parse(R"({"name": "r", "binary": "b"})"), "s.json");
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->pin_cpus);
  EXPECT_FALSE(s->ToJson().contains("pin_cpus"));
  s = ParseServerSpec(json::parse(R"({"name": "r", "binary": "b", "pin_cpus": false})"), "s.json");
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->pin_cpus);
  EXPECT_FALSE(ParseServerSpec(s->ToJson(), "again")->pin_cpus);
  s = ParseServerSpec(json::parse(R"({"name": "r", "binary": "b", "pin_cpus": "no"})"), "s.json");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("s.json: /pin_cpus: must be true or false"));
}

TEST(ServerSpecTest, RejectsMissingBinaryAndBadOptions) {
  Result<ServerSpec> s = ParseServerSpec(
      json::parse(R"({"name": "x", "options": {"port": 6000, "server::game_log_dir": "/tmp"}})"),
      "s.json");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("s.json: /: missing key \"binary\""));
  EXPECT_THAT(s.status().message(), HasSubstr("s.json: /options/port: option names look like"));
  EXPECT_THAT(s.status().message(),
              HasSubstr("s.json: /options/server::game_log_dir: is set by the worker"));
}

TEST(ServerSpecTest, TakesAnEnvironmentAndEnvPlaceholdersInItsBinary) {
  Result<ServerSpec> s =
      ParseServerSpec(json::parse(R"({"name": "r", "binary": "{env:PREFIX}/bin/rcssserver",
                      "env": {"LD_LIBRARY_PATH": "{env:PREFIX}/lib"}})"),
                      "s.json");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->env.at("LD_LIBRARY_PATH"), "{env:PREFIX}/lib");
  Result<ServerSpec> again = ParseServerSpec(s->ToJson(), "payload");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->env, s->env);
  EXPECT_EQ(again->binary, s->binary);

  Result<ServerSpec> bad = ParseServerSpec(
      json::parse(R"({"name": "r", "binary": "{port}/rcssserver", "env": {"X": "{team_name}"}})"),
      "s.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(
      bad.status().message(),
      HasSubstr("s.json: /binary: unknown placeholder {port} (known: {run_dir}, {env:NAME})"));
  EXPECT_THAT(bad.status().message(), HasSubstr("s.json: /env/X: unknown placeholder {team_name}"));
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
