// Extraction on a real minisim match: the samples the detector finds in the
// game log agree with the passes read independently from the text log's
// commands (dataset-spec.md §2 against rcssserver-reference.md §4.2).
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <map>
#include <set>
#include <tuple>

#include "analysis/dataset_writer.h"
#include "analysis/pass_detector.h"
#include "analysis/possession_detector.h"
#include "analysis/rcl_reader.h"
#include "tests/support/minisim_run.h"
#include "tests/support/sampling_relation.h"

namespace kickoff::analysis {
namespace {

using namespace std::chrono_literals;
using kickoff::testing::Sim;

using Pass = std::tuple<int, std::string, int, int>;  // cycle, team, passer, receiver

// Passes from the .rcl alone: the body commands of each cycle in play_on
// (the referee's lines give the playmode), then the same rule as the spec: a
// kick by A alone, followed as the next touching cycle by exactly one
// team-mate B's kick, tackle or catch.
struct RclPasses : RclHandler {
  struct Touch {
    std::string team;
    int unum;
    bool kick;
  };
  bool play_on = false;
  int cycle = -1;
  std::vector<Touch> touches;  // of `cycle`
  std::optional<std::pair<int, Touch>> pending;
  std::vector<Pass> passes;
  std::set<std::tuple<int, std::string, int>> kicks;  // every kick command in play_on

  void Flush() {
    if (touches.empty()) {
      return;
    }
    if (pending && touches.size() == 1 && touches[0].team == pending->second.team &&
        touches[0].unum != pending->second.unum) {
      passes.emplace_back(pending->first, pending->second.team, pending->second.unum,
                          touches[0].unum);
    }
    pending.reset();
    if (touches.size() == 1 && touches[0].kick) {
      pending = std::pair{cycle, touches[0]};
    }
    touches.clear();
  }
  void OnReferee(int, int, std::string_view msg) override {
    Flush();
    play_on = msg == "play_on";
    if (!play_on) {
      pending.reset();
    }
  }
  void OnRecv(const RclRecv& r) override {
    if (r.coach || r.unum == 0 || !play_on) {
      return;
    }
    if (r.time != cycle) {
      Flush();
      cycle = r.time;
    }
    for (const RclCommand& c : ParseRclCommands(r.message)) {
      if (c.name == "kick" || c.name == "tackle" || c.name == "catch") {
        touches.push_back({std::string(r.team), r.unum, c.name == "kick"});
        if (c.name == "kick") {
          kicks.emplace(r.time, std::string(r.team), r.unum);
        }
        break;
      }
      if (c.name == "dash" || c.name == "turn" || c.name == "move") {
        break;  // the cycle's body command was something else
      }
    }
  }
};

TEST(ExtractMinisimTest, SamplesAgreeWithThePassesOfTheTextLog) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({}, &why)) << why;
  sim.StartTeams();
  ASSERT_TRUE(sim.WaitServer(60s).has_value()) << "match did not end";

  std::vector<PassSample> samples;
  PassDetector detector([&](const PassSample& s) { samples.push_back(s); });
  ASSERT_TRUE(ReadRcg(sim.Rcg(), detector, {.strict = true}).ok());
  RclPasses rcl;
  ASSERT_TRUE(ReadRcl(sim.Rcl(), rcl, {.strict = true}).ok());
  rcl.Flush();

  std::set<Pass> from_rcg, from_rcl(rcl.passes.begin(), rcl.passes.end());
  for (const PassSample& s : samples) {
    from_rcg.emplace(s.cycle, s.team, s.passer, s.receiver);
    // Every sample is a kick command the passer sent in that cycle.
    EXPECT_EQ(rcl.kicks.count({s.cycle, s.team, s.passer}), 1u)
        << s.team << " " << s.passer << " at " << s.cycle;
  }
  size_t both = 0;
  for (const Pass& p : from_rcg) {
    both += from_rcl.count(p);
  }
  const auto& st = detector.stats();
  EXPECT_GT(st.samples[0], 100);
  EXPECT_GT(st.samples[1], 100);
  // The two readings differ only where a command did not become a touch (a
  // kick the server refused, a tackle that missed the ball): they agree on
  // nearly every pass (272 of 273 and 272 when this was written).
  EXPECT_GE(static_cast<double>(both), 0.97 * static_cast<double>(from_rcg.size()))
      << both << " of " << from_rcg.size() << " samples are rcl passes";
  EXPECT_GE(static_cast<double>(both), 0.97 * static_cast<double>(from_rcl.size()))
      << both << " of " << from_rcl.size() << " rcl passes are samples";

  // And the shards hold exactly these samples.
  ExtractOptions o;
  o.out_dir = sim.dir().File("shards");
  o.strict = true;
  Result<ExtractResult> r = ExtractLog(sim.Rcg(), o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->shards.size(), 6u);
  EXPECT_EQ(r->shards[0].team, "CYRUS2018");
  EXPECT_EQ(r->shards[0].samples, st.samples[0]);
  EXPECT_EQ(r->shards[3].team, "HELIOS2017");
  EXPECT_EQ(r->shards[3].samples, st.samples[1]);

  // The possession sampling of the same match (analysis/possession_detector.h).
  std::vector<PassSample> held;
  PossessionDetector possession([&](const PassSample& s) { held.push_back(s); });
  ASSERT_TRUE(ReadRcg(sim.Rcg(), possession, {.strict = true}).ok());
  const kickoff::testing::SamplingRelation rel = kickoff::testing::RelationOf(samples, held);
  // The minisim teams kick the ball on at once where helios-base dribbles:
  // far fewer possession samples per pass and self labels than on the real
  // logs (530 possession samples, 90 of them self labels, for 347 pass
  // samples when this was written; helios-base gives 14 per pass, 87% self).
  EXPECT_GT(rel.possession, rel.pass * 6 / 5);
  EXPECT_GT(rel.self_labels, rel.possession / 20);
  EXPECT_LT(rel.self_labels, rel.possession / 2);
  EXPECT_GE(rel.same_label, rel.pass * 9 / 10)
      << rel.same_label << " of " << rel.pass << " pass samples are possession samples with "
      << "their label";
  std::cout << "minisim: " << rel.pass << " pass samples, " << rel.possession
            << " possession samples (" << rel.self_labels << " self labels); " << rel.same_label
            << " pass samples are possession samples with the same label, "
            << rel.at_possession - rel.same_label << " with another\n";
}

}  // namespace
}  // namespace kickoff::analysis
