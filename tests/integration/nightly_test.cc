// scripts/nightly.sh end to end on minisim: a two-match spec submitted twice
// against kickoffd with a worker; the first night writes the batch's reports,
// the second compares with the first (same seeds, same results: exit 0).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/cluster.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

TEST(NightlyTest, SubmitsWaitsComparesAndWritesDatedReports) {
  Cluster c(30);
  c.StartWorker("w1", 2);
  json spec = {
      {"name", "tiny"},
      {"server", {{"profile", "minisim"}, {"options", {{"server::half_time", 150}}}}},
      {"seed", 4},
      {"matchups",
       {{{"left", "Cyrus2018"}, {"right", "Helios2017"}, {"rounds", 1}, {"swap_sides", true}}}}};
  const std::string spec_path = c.dir().Write("tiny.json", spec.dump(2));
  std::map<std::string, std::string> env = {{"KICKOFF_URL", c.url()},
                                            {"KICKOFF_TOKEN_FILE", c.dir().File("data/token")},
                                            {"NIGHTLY_DIR", c.dir().File("nightly")},
                                            {"KICKOFF", BinaryPath("kickoff")}};
  auto night = [&](int n) {
    const std::string tag = "night" + std::to_string(n);
    Subprocess p(
        {SourcePath("scripts/nightly.sh"), spec_path, SourcePath("configs/teams/minisim.json"),
         SourcePath("configs/servers/minisim.json")},
        "", c.dir().File(tag + ".out"), c.dir().File(tag + ".err"), env);
    auto st = p.Wait(120s);
    EXPECT_TRUE(st.has_value()) << tag << " did not end";
    return st ? st->code : -1;
  };
  EXPECT_EQ(night(1), 0) << ReadFile(c.dir().File("night1.err"));
  EXPECT_EQ(night(2), 0) << ReadFile(c.dir().File("night2.err"));
  // Two dated folders, one per batch.
  std::vector<std::string> dirs;
  for (const auto& e : std::filesystem::directory_iterator(c.dir().File("nightly"))) {
    dirs.push_back(e.path().string());
  }
  std::sort(dirs.begin(), dirs.end());
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_THAT(dirs[0], ::testing::MatchesRegex(".*/[0-9]{4}-[0-9]{2}-[0-9]{2}-batch1"));
  EXPECT_THAT(ReadFile(dirs[0] + "/batch.txt"), HasSubstr("label: nightly-tiny\nprevious: none\n"));
  EXPECT_FALSE(std::filesystem::exists(dirs[0] + "/compare.txt"));
  EXPECT_THAT(ReadFile(dirs[0] + "/results.md"), HasSubstr("Cyrus2018"));
  EXPECT_THAT(ReadFile(dirs[1] + "/batch.txt"),
              HasSubstr("batch: 2\nlabel: nightly-tiny\nprevious: 1\n"));
  const std::string compare = ReadFile(dirs[1] + "/compare.txt");
  EXPECT_THAT(compare, HasSubstr("Batch 2 (tiny) against batch 1 (tiny)"));
  EXPECT_THAT(compare, HasSubstr("no regression"));
  EXPECT_THAT(ReadFile(dirs[1] + "/compare.md"), HasSubstr("| Cyrus2018 | Helios2017 |"));
  EXPECT_THAT(ReadFile(c.dir().File("night2.out")), HasSubstr("Cyrus2018"));
  // kickoff batches lists both under the label, newest first.
  Subprocess list({BinaryPath("kickoff"), "batches", "--label", "nightly-tiny", "--format", "ids"},
                  "", c.dir().File("list.out"), c.dir().File("list.err"), env);
  ASSERT_TRUE(list.Wait(20s).has_value());
  EXPECT_EQ(ReadFile(c.dir().File("list.out")), "2\n1\n");
}

}  // namespace
}  // namespace kickoff::testing
