#include "sim/server/world.h"

#include <gtest/gtest.h>

namespace kickoff::sim {
namespace {

WorldConfig Quick() {
  WorldConfig c;
  c.half_cycles = 50;
  c.extra_halves = 0;
  c.penalty_shoot_outs = false;
  c.connect_wait = 3;
  c.kick_off_wait = 2;
  c.seed = 5;
  return c;
}

// Connects n players a side and steps until the kick-off.
void KickOff(World& w, int n = 11) {
  for (int i = 0; i < n; ++i) {
    w.Connect('l', i == 0);
    w.Connect('r', i == 0);
  }
  while (w.mode() == PlayMode::kBeforeKickOff) {
    w.Step();
  }
}

TEST(WorldTest, KickOffAfterWaitsAndHalfTime) {
  World w(Quick());
  KickOff(w);
  EXPECT_EQ(w.mode(), PlayMode::kKickOffL);
  EXPECT_EQ(w.time(), 0);
  while (w.mode() != PlayMode::kBeforeKickOff) {
    w.Step();
  }
  EXPECT_EQ(w.time(), 50);
  while (w.mode() == PlayMode::kBeforeKickOff) {
    w.Step();
  }
  EXPECT_EQ(w.mode(), PlayMode::kKickOffR);
  while (!w.finished()) {
    w.Step();
  }
  EXPECT_EQ(w.time(), 100);
}

TEST(WorldTest, KickCounterRisesOnlyForKickableBall) {
  World w(Quick());
  KickOff(w);
  Player& p = w.player('l', 11);
  // Far from the ball: a kick fault.
  w.Queue('l', 11, {BodyCommand::kKick, 100, 0});
  w.Step();
  EXPECT_EQ(p.counters[kCountKick], 0);
  EXPECT_EQ(p.flags, kKick | kKickFault);
  // Put it next to the ball (it is the kick-off side) and kick.
  p.pos = w.ball().pos - Vec2{0.5, 0};
  p.body = 0;
  w.Queue('l', 11, {BodyCommand::kKick, 100, 0});
  w.Step();
  EXPECT_EQ(p.counters[kCountKick], 1);
  EXPECT_EQ(p.flags, kKick);
  EXPECT_EQ(w.mode(), PlayMode::kPlayOn);
  EXPECT_GT(w.ball().vel.x, 1.0);
  // The opponents may not kick in our set play; in play_on only the first
  // body command of a cycle counts.
  Player& q = w.player('r', 11);
  q.pos = w.ball().pos + Vec2{0.5, 0};
  w.Queue('r', 11, {BodyCommand::kKick, 50, 0});
  w.Queue('r', 11, {BodyCommand::kDash, 100, 0});
  w.Step();
  EXPECT_EQ(q.counters[kCountKick], 1);
  EXPECT_EQ(q.counters[kCountDash], 0);
}

TEST(WorldTest, BallIntoTheGoalScores) {
  World w(Quick());
  KickOff(w);
  Player& p = w.player('l', 11);
  p.pos = w.ball().pos - Vec2{0.5, 0};
  w.Queue('l', 11, {BodyCommand::kKick, 10, 0});
  w.Step();
  ASSERT_EQ(w.mode(), PlayMode::kPlayOn);
  // Move the striker next to the goal with the ball.
  int guard = 0;
  while (w.mode() == PlayMode::kPlayOn && guard++ < 200) {
    Player& s = w.player('l', 11);
    s.pos = w.ball().pos - Vec2{0.5, 0};
    s.vel = {};
    double dir = (Vec2{60, 0} - w.ball().pos).Dir();
    s.body = dir;
    w.Queue('l', 11, {BodyCommand::kKick, 100, 0});
    w.Step();
  }
  EXPECT_EQ(w.mode(), PlayMode::kGoalL);
  EXPECT_EQ(w.score('l'), 1);
  // The clock stands still during the goal pause, then the other side kicks off.
  int t = w.time();
  while (w.mode() == PlayMode::kGoalL) {
    w.Step();
    EXPECT_EQ(w.time(), t);
  }
  EXPECT_EQ(w.mode(), PlayMode::kKickOffR);
}

TEST(WorldTest, SameSeedSameWorld) {
  auto run = [](uint64_t seed) {
    WorldConfig c = Quick();
    c.seed = seed;
    World w(c);
    KickOff(w);
    for (int i = 0; i < 40; ++i) {
      for (int u = 2; u <= 11; ++u) {
        w.Queue('l', u, {BodyCommand::kDash, 80, 0});
        w.Queue('r', u, {BodyCommand::kTurn, 30, 0});
      }
      w.Step();
    }
    return w.player('l', 5).pos;
  };
  EXPECT_EQ(run(3).x, run(3).x);
  EXPECT_EQ(run(3).y, run(3).y);
  EXPECT_NE(run(3).y, run(4).y);  // the noise is seeded
}

TEST(WorldTest, DisabledPlayerIsParked) {
  World w(Quick());
  KickOff(w);
  w.Disable('l', 10);
  EXPECT_FALSE(w.player('l', 10).enabled);
  EXPECT_EQ(w.player('l', 10).pos.x, -30);
  EXPECT_EQ(w.player('l', 10).pos.y, -37);
  EXPECT_EQ(w.connected('l'), 10);
}

TEST(WorldTest, AbsentTeamMeansNoExtraTime) {
  WorldConfig c = Quick();
  c.extra_halves = 2;
  c.penalty_shoot_outs = true;
  World w(c);
  for (int i = 0; i < 11; ++i) {
    w.Connect('l', i == 0);
  }
  while (!w.finished()) {
    w.Step();
  }
  bool without = false;
  for (const auto& e : w.TakeEvents()) {
    without |= e.text == "time_up_without_a_team";
  }
  EXPECT_TRUE(without);
  EXPECT_EQ(w.time(), 100);
  EXPECT_FALSE(w.penalties_taken());
}

}  // namespace
}  // namespace kickoff::sim
