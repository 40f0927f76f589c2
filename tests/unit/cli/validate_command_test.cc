#include "cli/validate_command.h"

#include <filesystem>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace kickoff::cli {
namespace {

using ::testing::HasSubstr;
using kickoff::testing::SourcePath;

std::vector<std::string> ShippedBatches() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("configs/matchups"))) {
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ValidateCommandTest, EveryShippedBatchIsValidOnBothRegistries) {
  for (const auto& [teams, server] :
       {std::pair{"configs/teams/minisim.json", "configs/servers/minisim.json"},
        std::pair{"configs/teams/example-real.json", "configs/servers/rcssserver.json"}}) {
    std::ostringstream out, err;
    ValidateOptions opts{ShippedBatches(), SourcePath(teams), SourcePath(server)};
    EXPECT_EQ(RunValidate(opts, out, err), 0) << err.str();
    EXPECT_EQ(err.str(), "");
    EXPECT_THAT(out.str(), HasSubstr("dataset-helios2017.json: 200 matches\n"));
    EXPECT_THAT(out.str(), HasSubstr("table3-cyrus2017-vs-cyrus2018.json: 600 matches\n"));
    EXPECT_THAT(out.str(), HasSubstr("ok: " + SourcePath("configs/matchups/demo.json")));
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
