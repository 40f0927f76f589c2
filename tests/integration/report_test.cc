// kickoff report table3 / compare against a real kickoffd, on batches whose
// results a fake worker reports through the API (no matches are played).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "tests/support/cluster.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Submits `rounds` x 2 matches of each team against each opponent and
// completes them all with score(team, opponent, i) = (team's goals,
// opponent's goals) for the i-th match of that pairing.
using ScoreFn = std::function<std::pair<int, int>(const std::string&, const std::string&, int)>;
int64_t PlayedBatch(Cluster& c, const std::vector<std::string>& teams,
                    const std::vector<std::string>& opponents, int rounds, const ScoreFn& score,
                    bool with_report = false) {
  json spec = {{"name", "fake"}, {"seed", 1}, {"matchups", json::array()}};
  if (with_report) {
    spec["report"] = {{"kind", "table3"}, {"baseline", "Cyrus2017"}, {"candidate", "Cyrus2018"}};
  }
  for (const auto& team : teams) {
    for (const auto& o : opponents) {
      spec["matchups"].push_back(
          {{"left", team}, {"right", o}, {"rounds", rounds}, {"swap_sides", true}});
    }
  }
  const int64_t batch = c.SubmitSpec(spec);
  client::ApiClient api = c.Api();
  std::map<std::string, int> seen;
  while (true) {
    auto lease = api.Call("POST", "/v1/lease",
                          json{{"worker", "fake"}, {"kinds", {"match"}}, {"slots", 50}});
    EXPECT_TRUE(lease.ok());
    if (!lease.ok() || (*lease)["tasks"].empty()) {
      break;
    }
    for (const json& t : (*lease)["tasks"]) {
      const json& m = t["payload"]["match"];
      const bool left =
          std::find(teams.begin(), teams.end(), m["left"].get<std::string>()) != teams.end();
      const std::string team = left ? m["left"] : m["right"];
      const std::string opponent = left ? m["right"] : m["left"];
      auto [mine, theirs] = score(team, opponent, seen[team + "/" + opponent]++);
      json result = {{"outcome", "completed"},
                     {"left_score", left ? mine : theirs},
                     {"right_score", left ? theirs : mine}};
      auto done =
          api.Call("POST", "/v1/tasks/" + std::to_string(t["id"].get<int64_t>()) + "/complete",
                   json{{"attempt_id", t["attempt_id"]}, {"success", true}, {"result", result}});
      EXPECT_TRUE(done.ok()) << done.status().ToString();
    }
  }
  return batch;
}

struct Cli {
  int code = -1;
  std::string out, err;
};

Cli RunKickoff(Cluster& c, std::vector<std::string> args) {
  args.insert(args.begin(), BinaryPath("kickoff"));
  args.insert(args.end(), {"--coordinator", c.url(), "--token-file", c.dir().File("data/token")});
  static int n = 0;
  const std::string tag = "cli" + std::to_string(n++);
  Subprocess p(args, "", c.dir().File(tag + ".out"), c.dir().File(tag + ".err"));
  auto st = p.Wait(30s);
  Cli r;
  r.code = st ? st->code : -1;
  r.out = ReadFile(c.dir().File(tag + ".out"));
  r.err = ReadFile(c.dir().File(tag + ".err"));
  return r;
}

TEST(ReportTest, CompareExitsThreeOnARegressionAndZeroOtherwise) {
  Cluster c(30);
  const std::vector<std::string> opponents = {"Helios2017", "Gliders2016"};
  // Last night: Cyrus2017 wins 2-0 or 1-0 against both.
  ScoreFn good = [](const std::string&, const std::string&, int i) {
    return std::pair{i % 2 == 0 ? 2 : 1, 0};
  };
  const int64_t old_batch = PlayedBatch(c, {"Cyrus2017"}, opponents, 10, good);
  // Tonight: the same against Gliders2016, but it loses to Helios2017.
  const int64_t bad_batch = PlayedBatch(
      c, {"Cyrus2017"}, opponents, 10, [&](const std::string& t, const std::string& o, int i) {
        return o == "Helios2017" ? std::pair{0, 1 + i % 2} : good(t, o, i);
      });
  const int64_t same_batch = PlayedBatch(c, {"Cyrus2017"}, opponents, 10, good);

  Cli bad = RunKickoff(c, {"report", "compare", "--batch", std::to_string(bad_batch), "--against",
                           std::to_string(old_batch)});
  EXPECT_EQ(bad.code, 3) << bad.out << bad.err;
  EXPECT_THAT(bad.out, ::testing::ContainsRegex("Cyrus2017 +Helios2017 .*REGRESSION"));
  EXPECT_THAT(bad.out, ::testing::Not(::testing::ContainsRegex("Gliders2016 .*REGRESSION")));
  EXPECT_THAT(bad.out, HasSubstr("1 regression(s) at alpha 0.050"));

  Cli same = RunKickoff(c, {"report", "compare", "--batch", std::to_string(same_batch), "--against",
                            std::to_string(old_batch), "--format", "md"});
  EXPECT_EQ(same.code, 0) << same.out << same.err;
  EXPECT_THAT(same.out, HasSubstr("no regression at alpha 0.050"));

  Cli missing = RunKickoff(
      c, {"report", "compare", "--batch", "999", "--against", std::to_string(old_batch)});
  EXPECT_EQ(missing.code, 2) << missing.err;
  EXPECT_THAT(missing.err, HasSubstr("batch 999"));
  Cli alpha = RunKickoff(c, {"report", "compare", "--batch", std::to_string(bad_batch), "--against",
                             std::to_string(old_batch), "--alpha", "2"});
  EXPECT_EQ(alpha.code, 2);
}

TEST(ReportTest, Table3FoldsSidesAndUsesTheBatchReportSection) {
  Cluster c(30);
  const std::vector<std::string> opponents = {"Helios2017", "Oxsy2017"};
  // Cyrus2017 draws on average (1-0, 1-1, 1-2, ...); Cyrus2018 wins 3-1.
  const int64_t batch = PlayedBatch(
      c, {"Cyrus2017", "Cyrus2018"}, opponents, 3,
      [](const std::string& t, const std::string&, int i) {
        return t == "Cyrus2017" ? std::pair{1, i % 3} : std::pair{3, 1};
      },
      true);
  const std::string base = std::to_string(batch);
  Cli t = RunKickoff(c, {"report", "table3", "--batch", base});
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_THAT(t.out, HasSubstr("Table 3: Cyrus2018 (candidate) against Cyrus2017 (baseline)"));
  // Six matches each, both sides folded into the team's view.
  EXPECT_THAT(t.out,
              ::testing::ContainsRegex(
                  "Helios2017 +1\\.0 – 1\\.0 \\(n=6\\) +3\\.0 – 1\\.0 \\(n=6\\) +\\+2\\.00 "));
  EXPECT_THAT(t.out, HasSubstr("Helios2017   Cyrus2017   2-2-2"));
  Cli csv = RunKickoff(c, {"report", "table3", "--batch", base, "--format", "csv"});
  EXPECT_EQ(csv.code, 0);
  EXPECT_THAT(csv.out, HasSubstr("\nHelios2017,Cyrus2018,candidate,6,0,,3.0,1.0,6,0,0,2.0,0.0,"));
  Cli other = RunKickoff(c, {"report", "table3", "--batch", base, "--baseline", "Gliders2016",
                             "--candidate", "Oxsy2017"});
  EXPECT_EQ(other.code, 0);  // Oxsy2017 met both Cyrus teams: two rows
  EXPECT_THAT(other.out, HasSubstr("Cyrus2018   - (n=0)"));
  Cli half = RunKickoff(c, {"report", "table3", "--batch", base, "--baseline", "Gliders2016"});
  EXPECT_EQ(half.code, 2);
  EXPECT_THAT(half.err, HasSubstr("give --baseline and --candidate together"));
}

}  // namespace
}  // namespace kickoff::testing
