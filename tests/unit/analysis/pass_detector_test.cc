// Pass detection and labels (dataset-spec.md §2) on hand-made logs with known
// play, the log-level checks of §7 (passer sanity, no leakage), shards, and
// the real rcssserver logs of ../shared/data.
#include "analysis/pass_detector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "analysis/dataset_writer.h"
#include "analysis/line_reader.h"
#include "tests/support/rcg_builder.h"
#include "tests/support/temp_dir.h"

namespace kickoff::analysis {
namespace {

using kickoff::testing::RcgBuilder;
using kickoff::testing::ReadFile;
using kickoff::testing::SharedData;
using kickoff::testing::SourcePath;
using kickoff::testing::TempDir;
using ::testing::HasSubstr;
using L = RcgBuilder;

struct Detected {
  std::vector<PassSample> samples;
  PassStats stats;
};

Detected Detect(const std::string& text) {
  TempDir dir;
  std::string path = dir.Write("t.rcg", text);
  Detected run;
  PassDetector d([&](const PassSample& s) { run.samples.push_back(s); });
  RcgReadOptions o;
  o.strict = true;
  Status st = ReadRcg(path, d, o);
  EXPECT_TRUE(st.ok()) << st.ToString();
  run.stats = d.stats();
  return run;
}

// A log in play_on with the ball at (x, y) held by player `holder`.
RcgBuilder Start(size_t holder, double x = 0, double y = 0, int version = 5) {
  RcgBuilder b(version);
  b.PlayMode("play_on");
  b.Ball(x, y);
  b.AtBall(holder);
  b.Show();
  return b;
}

// holder kicks at the current record, the ball travels `steps` records to
// receiver, who touches it at the last.
void Pass(RcgBuilder& b, size_t from, size_t to, int steps = 3) {
  b.Kick(from);
  const double x0 = b.player(from).x, y0 = b.player(from).y;
  const double x1 = b.player(to).x, y1 = b.player(to).y;
  for (int i = 1; i <= steps; ++i) {
    double f = static_cast<double>(i) / steps;
    b.Ball(x0 + f * (x1 - x0), y0 + f * (y1 - y0), 1.0, 0.2);
    if (i == steps) {
      b.AtBall(to);
    }
    b.Show();
  }
}

TEST(PassDetectorTest, APassBetweenTeamMatesIsASample) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  const int kick_time = b.time() - 1;
  Pass(b, L::L(5), L::L(7));
  b.Kick(L::L(7));  // the receiver's touch
  b.Show();
  Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 1u);
  const PassSample& s = r.samples[0];
  EXPECT_EQ(s.cycle, kick_time);
  EXPECT_EQ(s.side, 'l');
  EXPECT_EQ(s.team, "LEFT");
  EXPECT_EQ(s.opponent, "RIGHT");
  EXPECT_EQ(s.passer, 5);
  EXPECT_EQ(s.receiver, 7);
  EXPECT_NEAR(s.passer_ball_dist, 0.5, 1e-9);
  // Features from the kick's record: the ball where the passer kicked it.
  EXPECT_NEAR(s.features[0], (-10 + 52.5) / 105, 1e-9);
  EXPECT_EQ(r.stats.samples[0], 1);
}

TEST(PassDetectorTest, InterceptionIsDropped) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  Pass(b, L::L(5), L::R(3));
  b.Kick(L::R(3));
  b.Show();
  Detected r = Detect(b.text());
  EXPECT_TRUE(r.samples.empty());
  EXPECT_EQ(r.stats.intercepted, 1);
}

TEST(PassDetectorTest, DribbleThenPassGivesTheLastKickOnly) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  b.Kick(L::L(5));  // a dribble touch
  b.Ball(-8, 0, 0.5, 0);
  b.AtBall(L::L(5));
  b.Show();
  b.Show();
  const int second_kick = b.time() - 1;
  Pass(b, L::L(5), L::L(9));
  b.Kick(L::L(9));
  b.Show();
  Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].cycle, second_kick);
  EXPECT_EQ(r.samples[0].receiver, 9);
  EXPECT_EQ(r.stats.self_touches, 1);
}

TEST(PassDetectorTest, SetPieceKicksAreNotSamples) {
  RcgBuilder b(5);
  b.PlayMode("kick_in_l");
  b.Ball(0, -34);
  b.AtBall(L::L(8));
  b.Show();
  b.Kick(L::L(8));  // the kick-in, in a stopped playmode
  b.PlayMode("play_on");
  b.Ball(2, -30, 1, 1);
  b.Show();
  b.Ball(4, -26);
  b.AtBall(L::L(6));
  b.Show();
  const int pass_time = b.time() - 1;
  Pass(b, L::L(6), L::L(2));  // the first pass of the segment
  b.Kick(L::L(2));
  b.Show();
  Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].passer, 6);
  EXPECT_EQ(r.samples[0].cycle, pass_time);
}

TEST(PassDetectorTest, StoppageBeforeTheNextTouchDropsTheKick) {
  RcgBuilder b = Start(L::L(10), 40, 0);
  b.Kick(L::L(10));
  b.Ball(45, 0, 2, 0);
  b.Show();
  b.PlayMode("offside_l");
  b.Ball(47, 0);
  b.AtBall(L::L(11));
  b.Show(true);
  b.Kick(L::L(11));  // in the stoppage: not a touch of the segment
  b.Show(true);
  b.PlayMode("play_on");
  b.Show();
  b.Show();
  Detected r = Detect(b.text());
  EXPECT_TRUE(r.samples.empty());
  EXPECT_EQ(r.stats.segment_ended, 1);
}

TEST(PassDetectorTest, GoalEndsTheSegment) {
  RcgBuilder b = Start(L::L(9), 45, 0);
  b.Kick(L::L(9));
  b.Ball(50, 0, 2.5, 0);
  b.Show();
  b.PlayMode("goal_l");
  b.Score(1, 0);
  b.Ball(53, 0);
  b.Show(true);
  b.PlayMode("kick_off_r");
  b.Ball(0, 0);
  b.AtBall(L::L(2));  // a left player standing at the centre touches nothing in play_on
  b.Show();
  Detected r = Detect(b.text());
  EXPECT_TRUE(r.samples.empty());
  EXPECT_EQ(r.stats.segment_ended, 1);
}

TEST(PassDetectorTest, TwoPlayersTouchingAtOnceDropTheSample) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  b.Kick(L::L(5));
  b.Ball(-6, 0, 1, 0);
  b.Show();
  b.AtBall(L::L(6));
  b.player(L::R(6)).x = b.player(L::L(6)).x + 0.8;
  b.player(L::R(6)).y = 0;
  b.Show();
  b.Kick(L::L(6));
  b.Tackle(L::R(6));
  b.Show();
  Detected r = Detect(b.text());
  EXPECT_TRUE(r.samples.empty());
  EXPECT_EQ(r.stats.contested, 1);
  EXPECT_EQ(r.stats.touches, 3);
}

TEST(PassDetectorTest, SimultaneousKicksAreNotACandidate) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  b.player(L::R(4)).x = -9.5;
  b.player(L::R(4)).y = 0;
  b.Show();
  b.Kick(L::L(5));
  b.Kick(L::R(4));
  b.Ball(-5, 0, 1, 0);
  b.AtBall(L::L(7));
  b.Show();
  b.Kick(L::L(7));
  b.Show();
  Detected r = Detect(b.text());
  EXPECT_TRUE(r.samples.empty());
}

TEST(PassDetectorTest, DistanceGuardsRejectCounterRisesFarFromTheBall) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  b.player(L::L(5)).x = -10 - 1.2;  // beyond 0.3 + 0.7 + 0.085 + 0.1
  b.player(L::R(2)).x = -10;
  b.player(L::R(2)).y = 2.5;  // beyond the tackle reach
  b.Show();
  b.Kick(L::L(5));
  b.Tackle(L::R(2));
  b.Show();
  Detected r = Detect(b.text());
  EXPECT_EQ(r.stats.touches, 0);
  EXPECT_EQ(r.stats.rejected_kicks, 1);
  EXPECT_EQ(r.stats.rejected_tackles, 1);
}

TEST(PassDetectorTest, KickableAreaFollowsThePlayerType) {
  // Type 1 has kickable_margin 0.9: 1.2 m from the ball is within 0.3+0.9+0.085+0.1.
  RcgBuilder b = Start(L::L(5), -10, 0);
  b.player(L::L(5)).type = 1;
  b.player(L::L(5)).x = -11.2;
  b.Show();
  const int kick_time = b.time() - 1;
  Pass(b, L::L(5), L::L(3));
  b.Kick(L::L(3));
  b.Show();
  Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].cycle, kick_time);
  PassDetector d([](const PassSample&) {});
  d.OnServerParam({{"ball_size", "0.1"}});
  d.OnPlayerType(3, {{"player_size", "0.3"}, {"kickable_margin", "1.0"}});
  EXPECT_NEAR(d.KickableArea(3), 1.4, 1e-12);
  EXPECT_NEAR(d.KickableArea(9), 1.1, 1e-12);  // unknown type: the defaults
}

TEST(PassDetectorTest, TackleAndCatchByTeamMatesAreReceptions) {
  RcgBuilder b = Start(L::L(4), -20, 0);
  Pass(b, L::L(4), L::L(3));
  b.player(L::L(3)).x -= 1.2;  // a tackle from 1.7 m
  b.Show();
  b.Tackle(L::L(3));
  b.Show();
  // Then a back pass the goalie catches.
  b.AtBall(L::L(3));
  b.Show();
  Pass(b, L::L(3), L::L(1));
  b.Catch(L::L(1));
  b.Show();
  Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 2u);
  EXPECT_EQ(r.samples[0].receiver, 3);
  EXPECT_EQ(r.samples[1].passer, 3);
  EXPECT_EQ(r.samples[1].receiver, 1);
}

TEST(PassDetectorTest, RightSidePassesUseTheTeamFrame) {
  // The same pass on the right side, mirrored, gives the same features.
  auto build = [](bool right) {
    RcgBuilder b(6);
    b.PlayMode("play_on");
    const double s = right ? -1 : 1;
    b.Ball(s * -10, s * 5);
    for (size_t i = 0; i < 22; ++i) {  // a mirrored formation
      size_t src = right ? (i + 11) % 22 : i;
      b.player(i).x = s * (src < 11 ? -1.0 : 1.0) * (3.0 + static_cast<double>(src % 11) * 4.0);
      b.player(i).y = s * (-20.0 + static_cast<double>(src % 11) * 3.5);
      b.player(i).state = 0x1;
    }
    size_t passer = right ? L::R(5) : L::L(5);
    size_t receiver = right ? L::R(8) : L::L(8);
    b.player(passer).x = s * -10.5;
    b.player(passer).y = s * 5;
    b.Show();
    Pass(b, passer, receiver);
    b.Kick(receiver);
    b.Show();
    return b.text();
  };
  Detected l = Detect(build(false));
  Detected r = Detect(build(true));
  ASSERT_EQ(l.samples.size(), 1u);
  ASSERT_EQ(r.samples.size(), 1u);
  EXPECT_EQ(r.samples[0].side, 'r');
  EXPECT_EQ(r.samples[0].team, "RIGHT");
  EXPECT_EQ(r.samples[0].receiver, l.samples[0].receiver);
  for (size_t i = 0; i < kHighFeatureCount; ++i) {
    ASSERT_NEAR(l.samples[0].features[i], r.samples[0].features[i], 1e-12) << FeatureNames()[i];
  }
}

TEST(PassDetectorTest, MissingPlayersAreSentinelsAndCannotTouch) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  b.player(L::L(11)).state = 0;
  b.player(L::R(9)).state = 0;
  b.player(L::R(9)).x = -9.6;  // at the ball but disabled
  b.player(L::R(9)).y = 0;
  b.Show();
  b.Kick(L::R(9));
  Pass(b, L::L(5), L::L(2));
  b.Kick(L::L(2));
  b.Show();
  Detected r = Detect(b.text());
  ASSERT_EQ(r.samples.size(), 1u);
  const FeatureVector& v = r.samples[0].features;
  EXPECT_EQ(v[4 + 2 * 10], kMissingValue);  // tm11_x
  EXPECT_EQ(v[4 + 2 * 19], kMissingValue);  // op09_x
  EXPECT_EQ(v[352 + 10], kMissingValue);    // tm11_free_angle
}

// §7.5 on a longer hand-made game, and every reader version.
TEST(PassDetectorTest, PasserSanityOnEveryLogVersion) {
  for (int version : {4, 5, 6}) {
    RcgBuilder b = Start(L::L(2), -30, -10, version);
    const size_t chain[] = {L::L(2), L::L(4),  L::L(6), L::L(8),
                            L::L(6), L::L(10), L::L(9), L::L(11)};
    for (size_t i = 0; i + 1 < std::size(chain); ++i) {
      Pass(b, chain[i], chain[i + 1], 2 + static_cast<int>(i % 3));
    }
    b.Kick(L::L(11));
    b.Show();
    Detected r = Detect(b.text());
    ASSERT_EQ(r.samples.size(), std::size(chain) - 1) << "version " << version;
    PassDetector d([](const PassSample&) {});
    for (const PassSample& s : r.samples) {
      const double ball_passer = s.features[110 + static_cast<size_t>(s.passer - 1)] * 123;
      EXPECT_LE(ball_passer, d.KickableArea(0) + 0.1);
      EXPECT_NEAR(ball_passer, s.passer_ball_dist, 1e-9);
      EXPECT_GE(s.receiver - 1, 0);
      EXPECT_LE(s.receiver - 1, 10);
      EXPECT_NE(s.receiver - 1, s.passer - 1);
    }
  }
}

// §7.6: changing record t+1 or any later record leaves the features of the
// sample at t alone; only the label may change.
TEST(PassDetectorTest, LaterRecordsNeverLeakIntoFeatures) {
  auto build = [](bool change_later) {
    RcgBuilder b = Start(L::L(5), -10, 0);
    b.Kick(L::L(5));
    if (change_later) {  // everything after the kick record moves
      for (size_t i = 0; i < 22; ++i) {
        if (i != L::L(5)) {
          b.player(i).x += 1.5;
          b.player(i).vx = 0.7;
        }
      }
    }
    b.Ball(-7, 2, change_later ? 2.5 : 1.0, change_later ? -1.0 : 0.3);
    b.Show();
    const size_t to = change_later ? L::L(4) : L::L(7);
    b.AtBall(to);
    b.Show();
    b.Kick(to);
    b.Show();
    return b.text();
  };
  Detected a = Detect(build(false));
  Detected b = Detect(build(true));
  ASSERT_EQ(a.samples.size(), 1u);
  ASSERT_EQ(b.samples.size(), 1u);
  EXPECT_EQ(a.samples[0].features, b.samples[0].features);
  EXPECT_EQ(a.samples[0].receiver, 7);
  EXPECT_EQ(b.samples[0].receiver, 4);
}

TEST(ExtractLogTest, WritesOneShardPerTeamAndLevel) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  Pass(b, L::L(5), L::L(7));
  Pass(b, L::L(7), L::R(2));  // intercepted
  Pass(b, L::R(2), L::R(3));
  b.Kick(L::R(3));
  b.Show();
  TempDir dir;
  std::string log = dir.Write("20260101-LEFT_0-vs-RIGHT_0.rcg", b.text());
  ExtractOptions o;
  o.out_dir = dir.File("out");
  Result<ExtractResult> r = ExtractLog(log, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->log_id, "20260101-LEFT_0-vs-RIGHT_0");
  ASSERT_EQ(r->shards.size(), 6u);
  EXPECT_EQ(r->shards[0].team, "LEFT");
  EXPECT_EQ(r->shards[0].samples, 1);
  EXPECT_EQ(r->shards[3].team, "RIGHT");
  EXPECT_EQ(r->shards[3].samples, 1);
  const std::string low = ReadFile(dir.File("out/20260101-LEFT_0-vs-RIGHT_0.LEFT.low.csv"));
  EXPECT_TRUE(low.starts_with(ShardHeader(FeatureLevel::kLow) + "\n"));
  EXPECT_THAT(low, HasSubstr("\n20260101-LEFT_0-vs-RIGHT_0,1,l,LEFT,RIGHT,5,0.5,"));
  EXPECT_TRUE(low.ends_with(",7,6\n"));
  const std::string high = ReadFile(dir.File("out/20260101-LEFT_0-vs-RIGHT_0.RIGHT.high.csv"));
  EXPECT_THAT(high, HasSubstr(",r,RIGHT,LEFT,2,"));
  // Nothing half-written stays behind.
  for (const auto& e : std::filesystem::directory_iterator(dir.File("out"))) {
    EXPECT_FALSE(e.path().string().ends_with(".part")) << e.path();
  }
}

TEST(ExtractLogTest, GzipShardsAndOneLevel) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  Pass(b, L::L(5), L::L(7));
  b.Kick(L::L(7));
  b.Show();
  TempDir dir;
  std::string log = dir.Write("m.rcg", b.text());
  ExtractOptions o;
  o.out_dir = dir.File("out");
  o.teams = {"LEFT"};
  o.levels = {FeatureLevel::kMid};
  o.gzip = true;
  Result<ExtractResult> r = ExtractLog(log, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->shards.size(), 1u);
  EXPECT_EQ(r->shards[0].path, dir.File("out/m.LEFT.mid.csv.gz"));
  Result<std::unique_ptr<LineReader>> lines = LineReader::Open(r->shards[0].path);
  ASSERT_TRUE(lines.ok());
  std::string line;
  bool complete;
  ASSERT_TRUE((*lines)->Next(&line, &complete));
  EXPECT_EQ(line, ShardHeader(FeatureLevel::kMid));
  ASSERT_TRUE((*lines)->Next(&line, &complete));
  EXPECT_TRUE(line.ends_with(",7,6"));
  EXPECT_FALSE((*lines)->Next(&line, &complete));
}

TEST(ExtractLogTest, TeamNotInTheLogIsAnErrorAndLeavesNothing) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  Pass(b, L::L(5), L::L(7));
  b.Kick(L::L(7));
  b.Show();
  TempDir dir;
  std::string log = dir.Write("m.rcg", b.text());
  ExtractOptions o;
  o.out_dir = dir.File("out");
  o.teams = {"LEFT", "HELIOS"};
  Result<ExtractResult> r = ExtractLog(log, o);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(),
              HasSubstr("m.rcg: team HELIOS does not play in this log (left LEFT, right RIGHT)"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.File("out")));
}

TEST(ExtractLogTest, DamageIsCountedOrFatalInStrictMode) {
  RcgBuilder b = Start(L::L(5), -10, 0);
  b.Line("(show 3 ((b) 0 0 0");
  Pass(b, L::L(5), L::L(7));
  b.Kick(L::L(7));
  b.Show();
  TempDir dir;
  std::string log = dir.Write("m.rcg", b.text());
  ExtractOptions o;
  o.out_dir = dir.File("out");
  Result<ExtractResult> r = ExtractLog(log, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->damaged_lines, 1);
  EXPECT_THAT(r->first_damage, HasSubstr("line 9"));
  o.strict = true;
  o.out_dir = dir.File("strict");
  r = ExtractLog(log, o);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("m.rcg:9"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.File("strict")));
}

TEST(ExtractLogTest, LogIds) {
  EXPECT_EQ(LogId("/a/b/20260101-A_1-vs-B_2.rcg.gz"), "20260101-A_1-vs-B_2");
  EXPECT_EQ(LogId("x.rcg"), "x");
  EXPECT_EQ(LogId("dir/game.log"), "game.log");
  EXPECT_EQ(ShardFileName("x", "T", FeatureLevel::kHigh, Sampling::kPass, false), "x.T.high.csv");
  EXPECT_EQ(ShardFileName("x", "T", FeatureLevel::kLow, Sampling::kPossession, true),
            "x.T.possession.low.csv.gz");
}

TEST(RealLogTest, Rcssserver19LogGivesSamplesForBothTeams) {
  const std::string log = SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
  if (!std::filesystem::exists(log)) {
    GTEST_SKIP() << log << " is not here (../shared/data is not next to this checkout)";
  }
  TempDir dir;
  ExtractOptions o;
  o.out_dir = dir.path();
  o.strict = true;
  Result<ExtractResult> r = ExtractLog(log, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->damaged_lines, 0);
  EXPECT_EQ(r->left, "LEFT");
  EXPECT_EQ(r->right, "RIGHT");
  EXPECT_EQ(r->stats.shows, 6729);
  // helios-base dribbles with a kick nearly every cycle it holds the ball:
  // of 1321 kick-counter rises, most are followed by the kicker's own next
  // touch. About 60 passes a side reach a team-mate (57 and 58 when this
  // was written); some 40 are intercepted.
  EXPECT_GT(r->stats.samples[0], 40);
  EXPECT_GT(r->stats.samples[1], 40);
  EXPECT_GT(r->stats.self_touches, 800);
  EXPECT_GT(r->stats.intercepted, 20);
  EXPECT_LE(r->stats.kicks, 1321);
  ASSERT_EQ(r->shards.size(), 6u);
  EXPECT_EQ(r->shards[0].samples, r->stats.samples[0]);
  EXPECT_EQ(r->shards[5].samples, r->stats.samples[1]);
}

TEST(RealLogTest, Rcssserver15LogGivesSamples) {
  const std::string log = SharedData("20190314135110-CYRUS_0-vs-HELIOS2018_1.rcg.gz");
  if (!std::filesystem::exists(log)) {
    GTEST_SKIP() << log << " is not here (../shared/data is not next to this checkout)";
  }
  TempDir dir;
  ExtractOptions o;
  o.out_dir = dir.path();
  o.teams = {"HELIOS2018", "CYRUS"};
  o.strict = true;
  Result<ExtractResult> r = ExtractLog(log, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // 485 cycles: a handful of passes (3 and 16 when this was written).
  EXPECT_GT(r->stats.samples[0], 0);
  EXPECT_GT(r->stats.samples[1], 5);
  ASSERT_EQ(r->shards.size(), 6u);
  EXPECT_EQ(r->shards[0].team, "HELIOS2018");
  EXPECT_EQ(r->shards[0].samples, r->stats.samples[1]);
}

}  // namespace
}  // namespace kickoff::analysis
