#include "sim/server/options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace kickoff::sim {
namespace {

using ::testing::HasSubstr;

TEST(OptionsTest, RcssserverSyntaxVariants) {
  Options o;
  EXPECT_EQ(o.ParseCommandLine({"server::port=7000", "-server::coach_port=7001",
                                "--server::olcoach_port=7002", "server::synch_mode", "=", "on",
                                "server::auto_mode=TRUE"}),
            "");
  EXPECT_EQ(o.Int("server::port"), 7000);
  EXPECT_EQ(o.Int("server::coach_port"), 7001);
  EXPECT_EQ(o.Int("server::olcoach_port"), 7002);
  EXPECT_TRUE(o.Bool("server::synch_mode"));
  EXPECT_TRUE(o.Bool("server::auto_mode"));
  EXPECT_TRUE(o.Bool("server::penalty_shoot_outs"));  // the default
}

TEST(OptionsTest, ErrorsLikeRcssserver) {
  Options o;
  EXPECT_THAT(o.ParseCommandLine({"server::bogus=1"}),
              HasSubstr("'server' has no parameter called 'bogus'"));
  EXPECT_THAT(Options().ParseCommandLine({"-server::port", "6000"}), HasSubstr("'=' expected"));
  EXPECT_THAT(Options().ParseCommandLine({"server::port=abc"}), HasSubstr("expects an integer"));
  // A string that starts with digits must be quoted.
  EXPECT_THAT(Options().ParseCommandLine({"server::game_log_fixed_name=20240101_12"}),
              HasSubstr("quote string values"));
  Options q;
  EXPECT_EQ(q.ParseCommandLine({"server::game_log_fixed_name='20240101_12'"}), "");
  EXPECT_EQ(q.String("server::game_log_fixed_name"), "20240101_12");
  // Unknown namespaces are ignored, as rcssserver does.
  EXPECT_EQ(Options().ParseCommandLine({"sever::port=1"}), "");
  Options h;
  EXPECT_EQ(h.ParseCommandLine({"help"}), "");
  EXPECT_TRUE(h.help_requested());
}

TEST(OptionsTest, IncludeFilesAndComments) {
  testing::TempDir dir;
  dir.Write("inner.conf",
            "server::half_time = 60 // a comment\n/* block */ server::kick_off_wait = 5\n");
  dir.Write("outer.conf", "# outer\ninclude = 'inner.conf'\nserver::game_over_wait = 2\n");
  Options o;
  EXPECT_EQ(o.ParseCommandLine({"include=" + dir.File("outer.conf"), "server::half_time=30"}), "");
  EXPECT_EQ(o.Int("server::half_time"), 30);  // the command line comes later and wins
  EXPECT_EQ(o.Int("server::kick_off_wait"), 5);
  EXPECT_EQ(o.Int("server::game_over_wait"), 2);
  EXPECT_THAT(Options().ParseCommandLine({"include=" + dir.File("missing.conf")}),
              HasSubstr("cannot read include file"));
}

TEST(OptionsTest, ConfigDirIsCreatedAndVersionChecked) {
  testing::TempDir dir;
  Options o;
  EXPECT_EQ(o.ReadConfigDir(dir.File("conf")), "");
  std::string server_conf = testing::ReadFile(dir.File("conf/server.conf"));
  EXPECT_THAT(server_conf, HasSubstr(std::string("server::version = '") + kMinisimVersion + "'"));
  EXPECT_EQ(Options().ReadConfigDir(dir.File("conf")), "");  // reads back what it wrote
  dir.Write("conf/server.conf", "server::version = '18.0.0'\n");
  EXPECT_THAT(Options().ReadConfigDir(dir.File("conf")), HasSubstr("Version mismatched"));
}

}  // namespace
}  // namespace kickoff::sim
