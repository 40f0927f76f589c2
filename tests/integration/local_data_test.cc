// `kickoff results|status|batches|datasets|report --data DIR`: a data
// directory left by `kickoff run` read in place, without a kickoffd, and left
// as it was.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/sha256.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

TEST(LocalDataTest, TheResultsOfKickoffRunAreReadInPlaceAndTheDirectoryIsLeftAsItWas) {
  TempDir dir;
  nlohmann::json spec = nlohmann::json::parse(ReadFile(SourcePath("configs/matchups/demo.json")));
  spec["matchups"] = nlohmann::json::array({spec["matchups"][0]});
  spec["matchups"][0]["rounds"] = 1;
  spec["server"]["options"] = {{"server::half_time", 5}};
  spec.erase("report");
  const std::string batch = dir.Write("matchups/small.json", spec.dump());
  const std::string data = dir.File("data");
  CommandOutput run = RunCommand(
      {BinaryPath("kickoff"), "run", batch, "--teams", SourcePath("configs/teams/minisim.json"),
       "--server", SourcePath("configs/servers/minisim.json"), "--workers", "1", "--data", data},
      {}, 120s);
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  const std::string db_before = Sha256File(data + "/kickoff.db")->sha256;

  CommandOutput results = RunCommand({BinaryPath("kickoff"), "results", "1", "--data", data});
  ASSERT_EQ(results.code, 0) << results.err;
  // The log column is the path of each stored log, and it is there.
  std::vector<std::string> logs;
  for (const auto& e : fs::directory_iterator(data + "/artifacts")) {
    if (fs::exists(e.path() / "game.rcg.gz")) {
      logs.push_back((e.path() / "game.rcg.gz").string());
      EXPECT_THAT(results.out, HasSubstr(" " + logs.back() + " "));
    }
  }
  EXPECT_EQ(logs.size(), 2u) << results.out;
  for (const std::vector<std::string>& args : {std::vector<std::string>{"status", "1"},
                                               {"batches"},
                                               {"datasets"},
                                               {"results", "1", "--format", "json"}}) {
    std::vector<std::string> argv = {BinaryPath("kickoff")};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--data", data});
    CommandOutput o = RunCommand(argv);
    EXPECT_EQ(o.code, 0) << args[0] << ": " << o.err;
    EXPECT_FALSE(o.out.empty()) << args[0];
  }
  EXPECT_THAT(RunCommand({BinaryPath("kickoff"), "status", "1", "--data", data}).out,
              HasSubstr("2/2 done"));
  EXPECT_EQ(Sha256File(data + "/kickoff.db")->sha256, db_before);
  EXPECT_FALSE(fs::exists(data + "/kickoffd.addr"));

  CommandOutput none =
      RunCommand({BinaryPath("kickoff"), "results", "1", "--data", dir.File("matchups")});
  EXPECT_EQ(none.code, 2);
  EXPECT_THAT(none.err, HasSubstr(dir.File("matchups") + ": no kickoff.db in it"));
  EXPECT_FALSE(fs::exists(dir.File("matchups/kickoff.db")));
  CommandOutput both = RunCommand(
      {BinaryPath("kickoff"), "results", "1", "--data", data, "--coordinator", "127.0.0.1:1"});
  EXPECT_EQ(both.code, 2);
  EXPECT_THAT(both.err, HasSubstr("give --coordinator or --data, not both"));
}

}  // namespace
}  // namespace kickoff::testing
