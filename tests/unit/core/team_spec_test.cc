#include "core/team_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace kickoff {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

std::string ParseError(const std::string& text) {
  Result<TeamRegistry> r = TeamRegistry::Parse(json::parse(text), "teams.json", "/base");
  return r.ok() ? "" : r.status().message();
}

TEST(TeamSpecTest, ParsesEntryWithDefaults) {
  Result<TeamRegistry> r = TeamRegistry::Parse(json::parse(R"({"teams": [
      {"name": "Helios2017", "team_name": "HELIOS2017", "working_dir": "teams/helios",
       "argv": ["./start.sh", "-h", "{host}", "-p", "{port}", "-P", "{olcoach_port}", "-t", "{team_name}"]}]})"),
                                               "teams.json", "/base");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const TeamSpec* t = r->Find("Helios2017");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->team_name, "HELIOS2017");
  EXPECT_EQ(t->working_dir, "/base/teams/helios");
  EXPECT_TRUE(t->synch_mode);
  EXPECT_FALSE(t->detaches);
  EXPECT_EQ(r->Find("Nobody"), nullptr);
}

TEST(TeamSpecTest, RejectsInvalidRcssTeamName) {
  EXPECT_THAT(
      ParseError(R"({"teams": [{"name": "H", "team_name": "HELIOS 2017", "argv": ["x"]}]})"),
      HasSubstr("teams.json: /teams/0/team_name: \"HELIOS 2017\" is not a valid rcssserver "
                "team name (1-15 of [A-Za-z0-9_-])"));
  EXPECT_THAT(
      ParseError(R"({"teams": [{"name": "H", "team_name": "ABCDEFGHIJKLMNOP", "argv": ["x"]}]})"),
      HasSubstr("/teams/0/team_name: \"ABCDEFGHIJKLMNOP\" is not a valid rcssserver team name"));
}

TEST(TeamSpecTest, RejectsUnknownPlaceholder) {
  EXPECT_THAT(
      ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x", "-h", "{hots}"]}]})"),
      HasSubstr("teams.json: /teams/0/argv/2: unknown placeholder {hots} (known: {host}, {port}"));
  EXPECT_THAT(ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x", "{port"]}]})"),
              HasSubstr("/teams/0/argv/1: unknown placeholder {"));
}

TEST(TeamSpecTest, ModelArgvPassesTheModelFile) {
  EXPECT_THAT(
      ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x", "{model}"]}]})"),
      HasSubstr("/teams/0/argv/1: unknown placeholder {model}"));
  EXPECT_THAT(
      ParseError(
          R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x"], "model_argv": ["--m"]}]})"),
      HasSubstr("/teams/0/model_argv: must pass the model file: no {model} in it"));
  auto reg = TeamRegistry::Parse(
      json::parse(
          R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x"], "model_argv": ["--model={model}"]}]})"),
      "teams.json", "/");
  ASSERT_TRUE(reg.ok()) << reg.status().ToString();
  ArgvValues v;
  v.model = "/run/m.model";
  EXPECT_EQ(*ExpandArgv(reg->teams()[0].model_argv, v),
            std::vector<std::string>{"--model=/run/m.model"});
  EXPECT_EQ(reg->teams()[0].ToJson()["model_argv"], json::array({"--model={model}"}));
}

TEST(TeamSpecTest, RejectsDuplicateNames) {
  EXPECT_THAT(ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x"]},
                                       {"name": "H", "team_name": "G", "argv": ["x"]}]})"),
              HasSubstr("teams.json: /teams/1/name: duplicate team name \"H\""));
}

TEST(TeamSpecTest, RejectsEmptyArgvAndUnknownKeys) {
  EXPECT_THAT(ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": []}]})"),
              HasSubstr("teams.json: /teams/0/argv: must start with the program to run"));
  EXPECT_THAT(
      ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x"], "cmd": "x"}]})"),
      HasSubstr("teams.json: /teams/0/cmd: unknown key"));
  EXPECT_THAT(ParseError(R"({"teams": [{"name": "H", "team_name": "H"}]})"),
              HasSubstr("teams.json: /teams/0: missing key \"argv\""));
  EXPECT_THAT(ParseError(R"({"teams": []})"),
              HasSubstr("teams.json: /teams: must list at least one team"));
}

TEST(TeamSpecTest, ExpandsArgvWithoutShell) {
  ArgvValues v;
  v.host = "127.0.0.1";
  v.port = 7000;
  v.olcoach_port = 7002;
  v.team_name = "HELIOS2017";
  v.seed = 42;
  std::vector<std::string> argv = {
      "./start.sh", "-h",          "{host}",        "-p",         "{port}", "-P", "{olcoach_port}",
      "-t",         "{team_name}", "--seed={seed}", "$(rm -rf /)"};
  EXPECT_EQ(*ExpandArgv(argv, v),
            (std::vector<std::string>{"./start.sh", "-h", "127.0.0.1", "-p", "7000", "-P", "7002",
                                      "-t", "HELIOS2017", "--seed=42", "$(rm -rf /)"}));
}

TEST(TeamSpecTest, EnvAndEnvPlaceholdersAreReadAndExpandedOnTheWorker) {
  Result<TeamRegistry> r = TeamRegistry::Parse(json::parse(R"({"teams": [
      {"name": "H", "team_name": "H", "working_dir": "{env:KICKOFF_TEST_PREFIX}/teams/h",
       "argv": ["./start.sh", "-p", "{port}"],
       "env": {"LD_LIBRARY_PATH": "{env:KICKOFF_TEST_PREFIX}/lib", "TEAM_LOG": "{run_dir}/h.log"}}]})"),
                                               "teams.json", "/base");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const TeamSpec& t = r->teams()[0];
  // A working_dir that starts with a placeholder is the worker's to resolve.
  EXPECT_EQ(t.working_dir, "{env:KICKOFF_TEST_PREFIX}/teams/h");
  EXPECT_EQ(t.env.at("LD_LIBRARY_PATH"), "{env:KICKOFF_TEST_PREFIX}/lib");
  // The registry survives its trip through the task payload.
  Result<TeamRegistry> again = TeamRegistry::Parse(r->ToJson(), "payload", "/");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->teams()[0].env, t.env);

  ArgvValues v;
  v.run_dir = "/run/7";
  ::unsetenv("KICKOFF_TEST_PREFIX");
  Result<Environment> unset = ExpandEnvironment(t.env, v);
  ASSERT_FALSE(unset.ok());
  EXPECT_EQ(unset.status().message(),
            "env LD_LIBRARY_PATH: environment variable KICKOFF_TEST_PREFIX is not set");
  ::setenv("KICKOFF_TEST_PREFIX", "/opt/rcss", 1);
  Result<Environment> env = ExpandEnvironment(t.env, v);
  ASSERT_TRUE(env.ok()) << env.status().message();
  EXPECT_EQ(env->at("LD_LIBRARY_PATH"), "/opt/rcss/lib");
  EXPECT_EQ(env->at("TEAM_LOG"), "/run/7/h.log");
  EXPECT_EQ(*ExpandPlaceholders(t.working_dir, v), "/opt/rcss/teams/h");
  ::unsetenv("KICKOFF_TEST_PREFIX");
}

TEST(TeamSpecTest, RejectsBadEnvironments) {
  EXPECT_THAT(
      ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x"],
                                        "env": {"1X": "a", "RCSS_CONF_DIR": "/c", "N": 3, "M": "{model}"}}]})"),
      ::testing::AllOf(HasSubstr("teams.json: /teams/0/env/1X: an environment variable's name is"),
                       HasSubstr("teams.json: /teams/0/env/RCSS_CONF_DIR: is set by the worker"),
                       HasSubstr("teams.json: /teams/0/env/N: must be a string"),
                       HasSubstr("teams.json: /teams/0/env/M: unknown placeholder {model}")));
  EXPECT_THAT(ParseError(R"({"teams": [{"name": "H", "team_name": "H", "argv": ["{env:}"]}]})"),
              HasSubstr("/teams/0/argv/0: unknown placeholder {env:}"));
  EXPECT_THAT(
      ParseError(
          R"({"teams": [{"name": "H", "team_name": "H", "argv": ["x"], "working_dir": "{wd}"}]})"),
      HasSubstr("/teams/0/working_dir: unknown placeholder {wd}"));
}

TEST(TeamSpecTest, ShippedRegistriesLoad) {
  for (const char* f : {"configs/teams/minisim.json", "configs/teams/example-real.json"}) {
    Result<TeamRegistry> r = TeamRegistry::Load(testing::SourcePath(f));
    ASSERT_TRUE(r.ok()) << r.status().message();
    for (const char* name : {"Helios2017", "Gliders2016", "Oxsy2017", "Cyrus2017", "Cyrus2018"}) {
      EXPECT_NE(r->Find(name), nullptr) << f << " lacks " << name;
    }
  }
}

}  // namespace
}  // namespace kickoff
