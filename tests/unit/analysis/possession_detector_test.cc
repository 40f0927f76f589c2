// The possession sampling (analysis/possession_detector.h) on hand-made logs
// whose holders are known, and on the real rcssserver logs of
// ../shared/data: its counts, its labels, and how its samples relate to the
// pass samples of the same log.
#include "analysis/possession_detector.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <vector>

#include "analysis/dataset_writer.h"
#include "tests/support/rcg_builder.h"
#include "tests/support/sampling_relation.h"
#include "tests/support/temp_dir.h"

namespace kickoff::analysis {
namespace {

using kickoff::testing::RcgBuilder;
using kickoff::testing::RelationOf;
using kickoff::testing::SamplingRelation;
using kickoff::testing::SharedData;
using kickoff::testing::TempDir;
using L = RcgBuilder;

struct Detected {
  std::vector<PassSample> samples;
  PossessionStats stats;
};

Detected Detect(const std::string& text) {
  TempDir dir;
  const std::string path = dir.Write("t.rcg", text);
  Detected run;
  PossessionDetector d([&](const PassSample& s) { run.samples.push_back(s); });
  RcgReadOptions o;
  o.strict = true;
  const Status st = ReadRcg(path, d, o);
  EXPECT_TRUE(st.ok()) << st.ToString();
  run.stats = d.stats();
  return run;
}

// A show with the ball at (x, y) and nobody within reach of it.
void Loose(RcgBuilder& b, double x, double y) {
  b.Ball(x, y, 1.0, 0);
  b.Show();
}

// A show with player i holding the ball at (x, y).
void Held(RcgBuilder& b, size_t i, double x, double y) {
  b.Ball(x, y);
  b.AtBall(i);
  b.Show();
}

TEST(PossessionDetectorTest, EveryHeldCycleIsLabelledWithTheNextHolderAfterTheNextRecord) {
  RcgBuilder b;
  b.PlayMode("play_on");
  const int t0 = b.time();
  Held(b, L::L(5), -10, 0);  // t0: held by 5
  Held(b, L::L(5), -10, 0);  // t0 + 1: still 5
  Loose(b, -5, 0);           // in flight
  Held(b, L::L(7), 0, 0);    // t0 + 3: 7 has it
  Held(b, L::L(7), 0, 0);
  Held(b, L::L(7), 0, 0);   // labels t0 + 3 with 7 itself
  b.PlayMode("kick_in_r");  // the segment ends: t0 + 4 and t0 + 5 are dropped
  b.Show();
  const Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 3u);
  EXPECT_EQ(r.samples[0].cycle, t0);
  EXPECT_EQ(r.samples[0].passer, 5);
  EXPECT_EQ(r.samples[0].receiver, 7);
  EXPECT_EQ(r.samples[1].cycle, t0 + 1);
  EXPECT_EQ(r.samples[1].receiver, 7);
  EXPECT_EQ(r.samples[2].cycle, t0 + 3);
  EXPECT_EQ(r.samples[2].passer, 7);
  EXPECT_EQ(r.samples[2].receiver, 7);
  EXPECT_EQ(r.samples[0].side, 'l');
  EXPECT_EQ(r.samples[0].team, "LEFT");
  EXPECT_NEAR(r.samples[0].passer_ball_dist, 0.5, 1e-9);
  // Features from the sample's own record: the ball where 5 held it.
  EXPECT_NEAR(r.samples[0].features[0], (-10 + 52.5) / 105, 1e-9);
  EXPECT_EQ(r.stats.held, 5);  // not the loose ball's record, nor the kick-in's
  EXPECT_EQ(r.stats.samples[0], 3);
  EXPECT_EQ(r.stats.self_labels, 1);
  EXPECT_EQ(r.stats.segment_ended, 2);
  EXPECT_EQ(r.stats.lost, 0);
}

TEST(PossessionDetectorTest, TheVeryNextRecordIsSkipped) {
  RcgBuilder b;
  b.PlayMode("play_on");
  Held(b, L::L(5), -10, 0);
  b.player(L::L(5)).x = -30;
  Held(b, L::R(3), -10, 0);  // an opponent at once: skipped for the first sample
  b.player(L::R(3)).x = 20;  // and gone again
  Held(b, L::L(5), -10, 0);  // 5 again: the first sample is labelled 5, R3's is lost
  Held(b, L::L(5), -10, 0);
  Held(b, L::L(5), -10, 0);
  b.PlayMode("goal_l");
  b.Show();
  const Detected r = Detect(b.text());
  ASSERT_GE(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].passer, 5);
  EXPECT_EQ(r.samples[0].receiver, 5);
  EXPECT_EQ(r.stats.lost, 1);  // R3's sample: the next holder is on the other team
  EXPECT_EQ(r.stats.samples[1], 0);
  EXPECT_EQ(r.stats.samples[0], 2);  // the first, and the third record's (labelled by the fifth)
}

TEST(PossessionDetectorTest, AnOpponentHolderFirstDropsTheSample) {
  RcgBuilder b;
  b.PlayMode("play_on");
  Held(b, L::L(5), -10, 0);
  Loose(b, -5, 0);
  Loose(b, 0, 0);
  Held(b, L::R(2), 5, 0);  // intercepted
  Loose(b, 10, 0);
  Held(b, L::L(9), 12, 0);  // the left team has it back: R2's sample is lost
  const Detected r = Detect(b.text());
  EXPECT_TRUE(r.samples.empty());
  EXPECT_EQ(r.stats.lost, 2);
  EXPECT_EQ(r.stats.held, 3);
}

TEST(PossessionDetectorTest, RightSideSamplesAreInTheirTeamFrame) {
  RcgBuilder b;
  b.PlayMode("play_on");
  Held(b, L::R(4), 20, 10);
  Loose(b, 15, 10);
  Held(b, L::R(8), 10, 10);
  const Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].side, 'r');
  EXPECT_EQ(r.samples[0].team, "RIGHT");
  EXPECT_EQ(r.samples[0].opponent, "LEFT");
  EXPECT_EQ(r.samples[0].passer, 4);
  EXPECT_EQ(r.samples[0].receiver, 8);
  EXPECT_NEAR(r.samples[0].features[0], (-20 + 52.5) / 105, 1e-9);  // rotated by 180°
  EXPECT_EQ(r.stats.samples[1], 1);
}

TEST(PossessionDetectorTest, TheHolderIsTheFirstPresentPlayerWithinItsKickableArea) {
  LogContext log;
  log.OnServerParam({{"ball_size", "0.085"}});
  log.OnPlayerType(1, {{"player_size", "0.3"}, {"kickable_margin", "0.9"}});  // area 1.285
  RcgShow s;
  s.ball_x = 0;
  s.ball_y = 0;
  for (size_t i = 0; i < 22; ++i) {
    s.players[i].state = 1;
    s.players[i].x = 30;  // far away
  }
  EXPECT_FALSE(HolderOf(s, log).has_value());
  s.players[L::R(1)].x = 0.5;  // R1 within reach
  s.players[L::L(9)].x = 1.0;  // L9 within 1.085 too, and first in l1..l11, r1..r11 order
  EXPECT_EQ(HolderOf(s, log), L::L(9));
  s.players[L::L(9)].x = 1.1;  // beyond the default type's 1.085: by distance alone, no slack
  EXPECT_EQ(HolderOf(s, log), L::R(1));
  s.players[L::L(9)].type = 1;  // a type with a longer reach
  EXPECT_EQ(HolderOf(s, log), L::L(9));
  s.players[L::L(9)].state = 0;  // absent or disabled players hold nothing
  EXPECT_EQ(HolderOf(s, log), L::R(1));
}

// Both detectors over one log.
SamplingRelation Relation(const std::string& log) {
  std::vector<PassSample> pass, possession;
  PassDetector pd([&](const PassSample& s) { pass.push_back(s); });
  PossessionDetector qd([&](const PassSample& s) { possession.push_back(s); });
  EXPECT_TRUE(ReadRcg(log, pd, {.strict = true}).ok());
  EXPECT_TRUE(ReadRcg(log, qd, {.strict = true}).ok());
  return RelationOf(pass, possession);
}

TEST(PossessionRealLogTest, Rcssserver19LogInBothModes) {
  const std::string log = SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
  if (!std::filesystem::exists(log)) {
    GTEST_SKIP() << log << " is not here (../shared/data is not next to this checkout)";
  }
  TempDir dir;
  ExtractOptions o;
  o.out_dir = dir.path();
  o.levels = {FeatureLevel::kLow};
  o.sampling = {Sampling::kPass, Sampling::kPossession};
  o.strict = true;
  Result<ExtractResult> r = ExtractLog(log, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(r->possession.has_value());
  // Shards: team-major, then pass and possession.
  ASSERT_EQ(r->shards.size(), 4u);
  EXPECT_EQ(r->shards[0].sampling, Sampling::kPass);
  EXPECT_EQ(r->shards[1].sampling, Sampling::kPossession);
  EXPECT_EQ(std::filesystem::path(r->shards[1].path).filename(),
            "20261214023140-LEFT_1-vs-RIGHT_4.LEFT.possession.low.csv");
  EXPECT_EQ(r->shards[0].samples, r->stats.samples[0]);
  EXPECT_EQ(r->shards[1].samples, r->possession->samples[0]);
  EXPECT_EQ(r->shards[3].samples, r->possession->samples[1]);
  // helios-base holds the ball about 1,750 of the 6,000 cycles: 734 and 877
  // possession samples a side when this was written, against 57 and 58 pass
  // samples, and most (1,403 of the 1,611) are labelled with their own
  // holder: it dribbles, and the label of a held cycle is the holder itself.
  const PossessionStats& p = *r->possession;
  EXPECT_GT(p.samples[0], 500);
  EXPECT_GT(p.samples[1], 500);
  EXPECT_GT(p.samples[0], 8 * r->stats.samples[0]);
  const int64_t all = p.samples[0] + p.samples[1];
  EXPECT_GT(p.self_labels, all * 8 / 10);
  EXPECT_LT(p.self_labels, all * 95 / 100);
  EXPECT_GT(p.lost, 20);           // a ball that reaches an opponent first
  EXPECT_GT(p.segment_ended, 20);  // a stoppage before the next holder

  // Nearly every pass sample is also a possession sample with the same
  // label (114 of 115 when this was written): the passer holds the ball at
  // its kick, and the next holder after the ball has left is the receiver.
  // The rest: a kick from beyond the kickable area but within the 0.1 m the
  // pass rule allows (dataset-spec.md §2.1) has no holder by distance alone
  // (the one here: l9 at 0.91 m, cycle 4074); a ball that passes within
  // reach of an opponent (or another team-mate) without a touch on its way
  // drops the possession sample (or labels it with that player).
  const SamplingRelation rel = Relation(log);
  EXPECT_EQ(rel.pass, 115u);
  EXPECT_GE(rel.same_label, rel.pass * 95 / 100)
      << rel.same_label << " of " << rel.pass << " pass samples";
  EXPECT_EQ(rel.possession, static_cast<size_t>(all));
}

TEST(PossessionRealLogTest, Rcssserver15LogRelatesTheSameWay) {
  const std::string log = SharedData("20190314135110-CYRUS_0-vs-HELIOS2018_1.rcg.gz");
  if (!std::filesystem::exists(log)) {
    GTEST_SKIP() << log << " is not here (../shared/data is not next to this checkout)";
  }
  // 485 cycles of Cyrus against HELIOS2018: 19 pass and 95 possession
  // samples when this was written, every pass sample a possession sample
  // with its label.
  const SamplingRelation rel = Relation(log);
  EXPECT_GT(rel.possession, 4 * rel.pass);
  EXPECT_GE(rel.same_label, rel.pass * 9 / 10)
      << rel.same_label << " of " << rel.pass << " pass samples";
}

}  // namespace
}  // namespace kickoff::analysis
