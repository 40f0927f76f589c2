// The checks of dataset-spec.md §7 on the feature vector itself (the ones
// that need a log are in pass_detector_test.cc).
#include "analysis/pass_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "analysis/dataset_writer.h"
#include "analysis/pass_detector.h"
#include "core/enums.h"

namespace kickoff::analysis {
namespace {

constexpr double kTol = 1e-9;

// A show with every player present at a random spot of the pitch.
RcgShow RandomShow(std::mt19937& rng) {
  std::uniform_real_distribution<double> ux(-52.5, 52.5), uy(-34, 34), upv(-1.2, 1.2),
      ubv(-2.9, 2.9);
  RcgShow s;
  s.time = 100;
  s.ball_x = ux(rng);
  s.ball_y = uy(rng);
  s.ball_vx = ubv(rng);
  s.ball_vy = ubv(rng);
  for (size_t i = 0; i < 22; ++i) {
    RcgPlayer& p = s.players[i];
    p.side = i < 11 ? 'l' : 'r';
    p.unum = static_cast<int>(i % 11) + 1;
    p.state = 0x1;
    p.x = ux(rng);
    p.y = uy(rng);
    p.vx = upv(rng);
    p.vy = upv(rng);
  }
  s.player_count = 22;
  return s;
}

FeatureVector Features(const RcgShow& show, char side) {
  FeatureVector v;
  ComputePassFeatures(ToTeamFrame(show, side), &v);
  return v;
}

size_t Index(const std::string& name) {
  const auto& n = FeatureNames();
  for (size_t i = 0; i < n.size(); ++i) {
    if (n[i] == name) {
      return i;
    }
  }
  ADD_FAILURE() << "no feature " << name;
  return 0;
}

// §7.1: lengths, and each level a prefix of the next, in names and in rows.
TEST(PassFeaturesTest, LevelsHaveTheSpecLengthsAndArePrefixes) {
  EXPECT_EQ(FeatureNames().size(), 385u);
  EXPECT_EQ(FeatureCount(FeatureLevel::kLow), kLowFeatureCount);
  EXPECT_EQ(FeatureCount(FeatureLevel::kMid), kMidFeatureCount);
  EXPECT_EQ(FeatureCount(FeatureLevel::kHigh), kHighFeatureCount);
  std::mt19937 rng(1);
  PassSample s;
  s.cycle = 12;
  s.side = 'l';
  s.team = "A";
  s.opponent = "B";
  s.passer = 4;
  s.receiver = 9;
  ComputePassFeatures(ToTeamFrame(RandomShow(rng), 'l'), &s.features);
  std::string rows[3];
  std::string headers[3];
  const FeatureLevel levels[3] = {FeatureLevel::kLow, FeatureLevel::kMid, FeatureLevel::kHigh};
  const std::string tail = ",9,8\n";
  for (int i = 0; i < 3; ++i) {
    AppendShardRow("log", s, levels[i], &rows[i]);
    ASSERT_TRUE(rows[i].ends_with(tail)) << rows[i];
    rows[i].resize(rows[i].size() - tail.size());
    headers[i] = ShardHeader(levels[i]);
    headers[i].resize(headers[i].size() - std::string(",receiver,label").size());
    size_t commas = 0;
    for (char c : rows[i]) {
      commas += c == ',' ? 1 : 0;
    }
    EXPECT_EQ(commas, 6u + static_cast<size_t>(FeatureCount(levels[i])));
  }
  EXPECT_TRUE(rows[1].starts_with(rows[0] + ","));
  EXPECT_TRUE(rows[2].starts_with(rows[1] + ","));
  EXPECT_TRUE(headers[1].starts_with(headers[0] + ","));
  EXPECT_TRUE(headers[2].starts_with(headers[1] + ","));
}

TEST(PassFeaturesTest, ColumnNamesSitAtTheSpecIndexes) {
  const auto& n = FeatureNames();
  const std::vector<std::pair<size_t, std::string>> expect = {{0, "ball_x"},
                                                              {3, "ball_vy"},
                                                              {4, "tm01_x"},
                                                              {5, "tm01_y"},
                                                              {24, "tm11_x"},
                                                              {26, "op01_x"},
                                                              {47, "op11_y"},
                                                              {48, "tm01_vx"},
                                                              {49, "tm01_vy"},
                                                              {91, "op11_vy"},
                                                              {92, "ball_pt1_dist"},
                                                              {100, "ball_pt9_dist"},
                                                              {101, "ball_pt1_ang"},
                                                              {109, "ball_pt9_ang"},
                                                              {110, "ball_tm01_dist"},
                                                              {131, "ball_op11_dist"},
                                                              {132, "ball_tm01_ang"},
                                                              {153, "ball_op11_ang"},
                                                              {154, "tm01_pt1_dist"},
                                                              {162, "tm01_pt9_dist"},
                                                              {163, "tm02_pt1_dist"},
                                                              {351, "op11_pt9_dist"},
                                                              {352, "tm01_free_angle"},
                                                              {362, "tm11_free_angle"},
                                                              {363, "tm01_min_tm_dist"},
                                                              {374, "tm01_min_op_dist"},
                                                              {384, "tm11_min_op_dist"}};
  for (const auto& [i, name] : expect) {
    EXPECT_EQ(n[i], name) << "index " << i;
  }
}

// §7.2: every value is the sentinel or within [-0.1, 1.1].
TEST(PassFeaturesTest, ValuesAreTheSentinelOrNearTheUnitRange) {
  std::mt19937 rng(2);
  for (int round = 0; round < 500; ++round) {
    RcgShow show = RandomShow(rng);
    for (size_t i = 0; i < 22; ++i) {
      if (rng() % 7 == 0) {
        show.players[i].state = 0;
      }
    }
    for (char side : {'l', 'r'}) {
      FeatureVector v = Features(show, side);
      for (size_t i = 0; i < v.size(); ++i) {
        ASSERT_TRUE(v[i] == kMissingValue || (v[i] >= -0.1 && v[i] <= 1.1))
            << FeatureNames()[i] << " = " << v[i] << " in round " << round;
      }
    }
  }
}

// §7.3: distances recomputed from the denormalised level-L positions agree.
TEST(PassFeaturesTest, DistancesAgreeWithTheLevelLowPositions) {
  std::mt19937 rng(3);
  for (int round = 0; round < 200; ++round) {
    RcgShow show = RandomShow(rng);
    show.players[rng() % 22].state = 0;
    FeatureVector v = Features(show, round % 2 == 0 ? 'l' : 'r');
    auto px = [&](size_t j) { return v[4 + 2 * j] * 105 - 52.5; };
    auto py = [&](size_t j) { return v[5 + 2 * j] * 68 - 34; };
    auto present = [&](size_t j) { return v[4 + 2 * j] != kMissingValue; };
    const double bx = v[0] * 105 - 52.5, by = v[1] * 68 - 34;
    const auto& pts = ReferencePoints();
    for (size_t k = 0; k < 9; ++k) {
      EXPECT_NEAR(v[92 + k] * 123, std::hypot(bx - pts[k].x, by - pts[k].y), 1e-6);
    }
    for (size_t j = 0; j < 22; ++j) {
      if (!present(j)) {
        EXPECT_EQ(v[110 + j], kMissingValue);
        EXPECT_EQ(v[154 + 9 * j], kMissingValue);
        continue;
      }
      EXPECT_NEAR(v[110 + j] * 123, std::hypot(bx - px(j), by - py(j)), 1e-6);
      for (size_t k = 0; k < 9; ++k) {
        EXPECT_NEAR(v[154 + 9 * j + k] * 123, std::hypot(px(j) - pts[k].x, py(j) - pts[k].y), 1e-6);
      }
    }
    for (size_t i = 0; i < 11; ++i) {
      if (!present(i)) {
        EXPECT_EQ(v[363 + i], kMissingValue);
        EXPECT_EQ(v[374 + i], kMissingValue);
        continue;
      }
      double tm = 1e9, op = 1e9;
      for (size_t j = 0; j < 22; ++j) {
        if (j != i && present(j)) {
          double d = std::hypot(px(i) - px(j), py(i) - py(j));
          (j < 11 ? tm : op) = std::min(j < 11 ? tm : op, d);
        }
      }
      EXPECT_NEAR(v[363 + i] * 123, tm, 1e-6);
      EXPECT_NEAR(v[374 + i] * 123, op, 1e-6);
    }
  }
}

// §7.4: a left pass and its 180° reflection made by the right team give the
// same vector.
TEST(PassFeaturesTest, MirroredRightSidePassGivesTheSameVector) {
  std::mt19937 rng(4);
  for (int round = 0; round < 100; ++round) {
    RcgShow left = RandomShow(rng);
    left.players[rng() % 22].state = 0;
    RcgShow right = left;
    right.ball_x = -left.ball_x;
    right.ball_y = -left.ball_y;
    right.ball_vx = -left.ball_vx;
    right.ball_vy = -left.ball_vy;
    for (size_t i = 0; i < 22; ++i) {
      const RcgPlayer& p = left.players[i];
      RcgPlayer& q = right.players[(i + 11) % 22];
      q = p;
      q.side = p.side == 'l' ? 'r' : 'l';
      q.x = -p.x;
      q.y = -p.y;
      q.vx = -p.vx;
      q.vy = -p.vy;
    }
    FeatureVector a = Features(left, 'l');
    FeatureVector b = Features(right, 'r');
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i], b[i]) << FeatureNames()[i] << " in round " << round;
    }
  }
}

TEST(PassFeaturesTest, RightSideIsRotatedIntoTheTeamFrame) {
  RcgShow show;
  show.ball_x = 10;
  show.ball_y = -5;
  show.ball_vx = 1;
  show.ball_vy = 0.5;
  show.players[11 + 4].state = 0x1;  // r5, the passer's team-mate 5
  show.players[11 + 4].x = 20;
  show.players[11 + 4].y = 3;
  show.players[4].state = 0x1;  // l5, an opponent now
  show.players[4].x = -30;
  TeamFrame f = ToTeamFrame(show, 'r');
  EXPECT_EQ(f.ball_x, -10);
  EXPECT_EQ(f.ball_y, 5);
  EXPECT_EQ(f.ball_vx, -1);
  ASSERT_TRUE(f.slots[4].present);
  EXPECT_EQ(f.slots[4].x, -20);
  EXPECT_EQ(f.slots[4].y, -3);
  ASSERT_TRUE(f.slots[15].present);
  EXPECT_EQ(f.slots[15].x, 30);
  EXPECT_FALSE(f.slots[0].present);
}

TEST(PassFeaturesTest, MissingPlayersGiveTheSentinel) {
  TeamFrame f;
  f.slots[0] = {true, -40, 0, 0, 0};  // tm01 alone against nobody
  FeatureVector v;
  ComputePassFeatures(f, &v);
  for (const char* name :
       {"tm02_x", "tm02_vy", "op03_x", "ball_tm02_dist", "ball_op05_ang", "op11_pt9_dist",
        "tm02_free_angle", "tm02_min_tm_dist", "tm02_min_op_dist"}) {
    EXPECT_EQ(v[Index(name)], kMissingValue) << name;
  }
  // Minimum over an empty set: no other team-mate, no opponent.
  EXPECT_EQ(v[Index("tm01_min_tm_dist")], kMissingValue);
  EXPECT_EQ(v[Index("tm01_min_op_dist")], kMissingValue);
  EXPECT_EQ(v[Index("tm01_free_angle")], 1.0);  // no blockers
  EXPECT_NEAR(v[Index("tm01_x")], 12.5 / 105, kTol);
}

// §7.7: the reference points for a ball at the centre spot.
TEST(PassFeaturesTest, ReferencePointSpotCheck) {
  TeamFrame f;
  FeatureVector v;
  ComputePassFeatures(f, &v);
  EXPECT_EQ(v[Index("ball_pt1_dist")], 0);
  EXPECT_NEAR(v[Index("ball_pt2_dist")], 52.5 / 123, kTol);
  EXPECT_NEAR(v[Index("ball_pt2_ang")], 0.5, kTol);
  EXPECT_NEAR(v[Index("ball_pt3_ang")], 1.0, kTol);
  EXPECT_NEAR(v[Index("ball_pt1_ang")], 0.5, kTol);  // a == b: angle 0
  EXPECT_NEAR(v[Index("ball_pt4_dist")], 41.5 / 123, kTol);
  EXPECT_NEAR(v[Index("ball_pt6_ang")], (std::atan2(-34, 52.5) * 180 / M_PI + 180) / 360, kTol);
}

// §7.8: the free angle.
TEST(PassFeaturesTest, FreeAngleSpotCheck) {
  TeamFrame f;
  f.slots[1] = {true, 10, 0, 0, 0};  // tm02
  f.slots[11] = {true, 5, 5, 0, 0};  // op01, nearer the ball
  FeatureVector v;
  ComputePassFeatures(f, &v);
  EXPECT_NEAR(v[Index("tm02_free_angle")], 0.25, kTol);
  f.slots[11] = {true, 20, 5, 0, 0};  // farther than the team-mate: no blocker
  ComputePassFeatures(f, &v);
  EXPECT_EQ(v[Index("tm02_free_angle")], 1.0);
  // Missing opponents never block.
  f.slots[11] = {false, 5, 5, 0, 0};
  ComputePassFeatures(f, &v);
  EXPECT_EQ(v[Index("tm02_free_angle")], 1.0);
  // The separation wraps across ±180°.
  f.slots[1] = {true, -10, 0.1, 0, 0};
  f.slots[11] = {true, -5, -0.1, 0, 0};
  ComputePassFeatures(f, &v);
  const double sep = 360 - AngleDeg(0, 0, -10, 0.1) + AngleDeg(0, 0, -5, -0.1);
  EXPECT_NEAR(v[Index("tm02_free_angle")], std::fabs(WrapDeg(sep)) / 180, kTol);
  EXPECT_LT(v[Index("tm02_free_angle")], 0.05);
}

TEST(PassFeaturesTest, AngleHelpers) {
  EXPECT_EQ(AngleDeg(0, 0, 0, 0), 0);
  EXPECT_EQ(AngleDeg(0, 0, -1, 0), 180);
  EXPECT_EQ(AngleDeg(0, 0, -1, -0.0), 180);  // never -180
  EXPECT_NEAR(AngleDeg(0, 0, 0, 1), 90, kTol);
  EXPECT_EQ(WrapDeg(180), 180);
  EXPECT_EQ(WrapDeg(-180), 180);
  EXPECT_NEAR(WrapDeg(270), -90, kTol);
  EXPECT_NEAR(WrapDeg(-350), 10, kTol);
  EXPECT_NEAR(WrapDeg(720 + 45), 45, kTol);
}

}  // namespace
}  // namespace kickoff::analysis
