#include "cli/validate_command.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "tests/support/temp_dir.h"

namespace kickoff::cli {
namespace {

using kickoff::testing::SourcePath;
using ::testing::HasSubstr;

// The shipped batches for the minisim and example registries, or (real) those
// for the real stack's (configs/teams/rcss-prefix.json).
std::vector<std::string> ShippedBatches(bool real) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("configs/matchups"))) {
    if ((e.path().filename().string().rfind("real-", 0) == 0) == real) {
      files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ValidateCommandTest, EveryShippedBatchIsValidOnBothRegistries) {
  for (const auto& [teams, server] :
       {std::pair{"configs/teams/minisim.json", "configs/servers/minisim.json"},
        std::pair{"configs/teams/example-real.json", "configs/servers/rcssserver.json"}}) {
    std::ostringstream out, err;
    const bool minisim = std::string(teams).find("minisim") != std::string::npos;
    std::vector<std::string> batches = ShippedBatches(false);
    if (!minisim) {
      // The null tests of minisim's styles (aa-*.json) play twins that only
      // minisim's registry has: a real Oxsy2017 cannot take a second name.
      std::erase_if(batches, [](const std::string& f) {
        return std::filesystem::path(f).filename().string().rfind("aa-", 0) == 0;
      });
    }
    ValidateOptions opts{batches, SourcePath(teams), SourcePath(server)};
    // The example registry's teams are not installed here.
    opts.local_checks = minisim;
    EXPECT_EQ(RunValidate(opts, out, err), 0) << err.str();
    EXPECT_EQ(err.str(), "");
    EXPECT_THAT(out.str(), HasSubstr("dataset-helios2017.json: 200 matches\n"));
    EXPECT_THAT(out.str(), HasSubstr("table3-cyrus2017-vs-cyrus2018.json: 600 matches\n"));
    EXPECT_THAT(out.str(), HasSubstr("ok: " + SourcePath("configs/matchups/demo.json")));
    if (minisim) {
      EXPECT_THAT(out.str(), HasSubstr("aa-oxsy2017.json: 200 matches\n"));
    }
  }
  // The real stack's: the study of the Cyrus2DBase variant needs its
  // registry (configs/teams/rcss-kickoff.json), the others rcss-prefix.json.
  std::vector<std::string> real_batches = ShippedBatches(true);
  const std::string study = SourcePath("configs/matchups/real-experiment-2018.json");
  ASSERT_EQ(std::erase(real_batches, study), 1u);
  std::ostringstream out, err;
  ValidateOptions real{real_batches, SourcePath("configs/teams/rcss-prefix.json"), ""};
  real.local_checks = false;
  EXPECT_EQ(RunValidate(real, out, err), 0) << err.str();
  EXPECT_THAT(out.str(), HasSubstr("real-cyrus2dbase-vs-helios-base.json: 40 matches\n"));
  std::ostringstream study_out, study_err;
  ValidateOptions kit{{study}, SourcePath("configs/teams/rcss-kickoff.json"), ""};
  kit.local_checks = false;
  EXPECT_EQ(RunValidate(kit, study_out, study_err), 0) << study_err.str();
  EXPECT_THAT(study_out.str(), HasSubstr("real-experiment-2018.json: 420 matches at most"));
}

TEST(ValidateCommandTest, WhatCannotStartHereIsAnErrorNamingFileAndPointer) {
  kickoff::testing::TempDir dir;
  const std::string batch = dir.Write("matchups/b.json", R"({"name": "b",
      "server": {"profile": "nowhere"}, "matchups": [{"left": "A", "right": "B", "rounds": 1}]})");
  const std::string teams = dir.Write("teams.json", R"({"teams": [
      {"name": "A", "team_name": "A", "argv": ["./start.sh"], "working_dir": "no-such-dir"},
      {"name": "B", "team_name": "B", "argv": ["no-such-team-binary"]},
      {"name": "C", "team_name": "C", "argv": ["{env:KICKOFF_TEST_UNSET}/start.sh"]},
      {"name": "D", "team_name": "D", "argv": ["./start.sh"], "working_dir": "{run_dir}/team"}]})");
  {
    std::ostringstream out, err;
    EXPECT_EQ(RunValidate(ValidateOptions{{batch}, teams, ""}, out, err), 2);
    EXPECT_THAT(err.str(),
                HasSubstr(batch + ": /server/profile: no profile \"nowhere\": looked for " +
                          dir.File("servers/nowhere.json") + ", configs/servers/nowhere.json"));
    EXPECT_EQ(out.str(), "");
  }
  const std::string server =
      dir.Write("servers/nowhere.json", R"({"name": "nowhere", "binary": "/no/such/rcssserver"})");
  {
    std::ostringstream out, err;
    EXPECT_EQ(RunValidate(ValidateOptions{{batch}, teams, ""}, out, err), 2);
    EXPECT_THAT(err.str(),
                HasSubstr(server + ": /binary: /no/such/rcssserver: not an executable file"));
    EXPECT_THAT(err.str(), HasSubstr(teams + ": /teams/0/working_dir: " + dir.File("no-such-dir") +
                                     " is not a directory here"));
    EXPECT_THAT(err.str(), HasSubstr(teams + ": /teams/1/argv/0: no-such-team-binary: not found"));
    EXPECT_THAT(err.str(), ::testing::Not(HasSubstr("/teams/2")));  // C does not play
  }
  {
    std::ostringstream out, err;
    ValidateOptions syntax{{batch}, teams, ""};
    syntax.local_checks = false;
    EXPECT_EQ(RunValidate(syntax, out, err), 0) << err.str();
  }
  const std::string batch_c = dir.Write("matchups/c.json", R"({"name": "c",
      "server": {"profile": "nowhere"}, "matchups": [{"left": "C", "right": "B", "rounds": 1}]})");
  {
    ::unsetenv("KICKOFF_TEST_UNSET");
    std::ostringstream out, err;
    EXPECT_EQ(RunValidate(ValidateOptions{{batch_c}, teams, ""}, out, err), 2);
    EXPECT_THAT(err.str(),
                HasSubstr(teams + ": /teams/2/argv/0: {env:KICKOFF_TEST_UNSET}: the environment "
                                  "variable KICKOFF_TEST_UNSET is not set here"));
  }
  // A program relative to a per-match working directory is the worker's to find.
  const std::string batch_d = dir.Write("matchups/d.json", R"({"name": "d",
      "server": {"profile": "nowhere"}, "matchups": [{"left": "D", "right": "B", "rounds": 1}]})");
  {
    std::ostringstream out, err;
    EXPECT_EQ(RunValidate(ValidateOptions{{batch_d}, teams, ""}, out, err), 2);
    EXPECT_THAT(err.str(), ::testing::Not(HasSubstr("/teams/3")));
    EXPECT_THAT(err.str(), HasSubstr("/teams/1/argv/0"));  // B still is checked
  }
}

TEST(ValidateCommandTest, BrokenCopyExitsTwoNamingFileAndPointer) {
  kickoff::testing::TempDir dir;
  std::string text = kickoff::testing::ReadFile(SourcePath("configs/matchups/demo.json"));
  auto pos = text.find("\"rounds\": 3");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 11, "\"rounds\": -1");
  std::string broken = dir.Write("broken.json", text);
  std::ostringstream out, err;
  ValidateOptions opts{{SourcePath("configs/matchups/demo.json"), broken},
                       SourcePath("configs/teams/minisim.json"),
                       ""};
  EXPECT_EQ(RunValidate(opts, out, err), 2);
  EXPECT_THAT(err.str(), HasSubstr(broken + ": /matchups/0/rounds: must be a positive integer"));
  EXPECT_THAT(out.str(), HasSubstr("demo.json: 36 matches"));  // the good file still says ok
}

TEST(ValidateCommandTest, BadRegistryIsReported) {
  kickoff::testing::TempDir dir;
  std::string teams = dir.Write("teams.json", R"({"teams": [{"name": "X", "team_name": "X"}]})");
  std::ostringstream out, err;
  ValidateOptions opts{{SourcePath("configs/matchups/demo.json")}, teams, ""};
  EXPECT_EQ(RunValidate(opts, out, err), 2);
  EXPECT_THAT(err.str(), HasSubstr(teams + ": /teams/0: missing key \"argv\""));
}

}  // namespace
}  // namespace kickoff::cli
