// sim/local/local_match.h against the processes: minisim and two
// minisim-teams on loopback play the game PlayLocalMatch plays in one
// process from the same seeds, so that the null study (bench/null_bench.cc)
// measures what `kickoff run` plays.
#include "sim/local/local_match.h"

#include <gtest/gtest.h>

#include "tests/support/minisim_run.h"
#include "tests/support/rcg_scan.h"

namespace kickoff::testing {
namespace {

using namespace std::chrono_literals;

struct Played {
  int score_l = -1, score_r = -1;
  double ball_x = 0, ball_y = 0;  // in the last show
  int last_time = 0;
};

// A match of `half` seconds a half, CYRUS2017 (left) against HELIOS2017, the
// server seeded with `seed` and each team given --seed `seed`, as the
// worker and configs/teams/minisim.json do.
Played PlayProcesses(int seed, int half) {
  Sim sim;
  std::string why;
  // A kick-off wait and a synch timeout long enough that no player's answer
  // misses its step on a loaded machine (sim/README.md: the processes play
  // the seed's game only while every answer is in time).
  const std::vector<std::string> extra = {
      "server::half_time=" + std::to_string(half), "player::random_seed=" + std::to_string(seed),
      "server::kick_off_wait=300", "minisim::synch_timeout_ms=60000"};
  EXPECT_TRUE(sim.StartServer(extra, &why)) << why;
  sim.StartTeam("CYRUS2017", "cyrus2017", seed);
  WaitFor([&] { return sim.ServerOut().find("(CYRUS2017 1) connected") != std::string::npos; }, 5s);
  sim.StartTeam("HELIOS2017", "helios2017", seed);
  const auto st = sim.WaitServer(60s);
  EXPECT_TRUE(st && st->exited && st->code == 0) << sim.ServerErr();
  Played p;
  const ScannedLog log = ScanRcg(sim.Rcg());
  p.score_l = 0;
  p.score_r = 0;
  for (const auto& [t, m] : log.playmodes) {
    p.score_l += m == "goal_l";
    p.score_r += m == "goal_r";
  }
  if (!log.shows.empty()) {
    p.ball_x = log.shows.back().ball_x;
    p.ball_y = log.shows.back().ball_y;
    p.last_time = log.shows.back().time;
  }
  return p;
}

TEST(LocalMatchTest, PlaysTheGameTheProcessesPlayFromTheSameSeeds) {
  const sim::Style cyrus = *sim::FindStyle("cyrus2017");
  const sim::Style helios = *sim::FindStyle("helios2017");
  int goals = 0;
  for (int seed : {3, 2018, 41}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Played real = PlayProcesses(seed, 60);
    sim::LocalMatchConfig c;
    c.left = cyrus;
    c.right = helios;
    c.server_seed = c.left_seed = c.right_seed = static_cast<uint64_t>(seed);
    c.world = sim::MinisimProfileWorld(60);
    const sim::LocalMatchResult local = sim::PlayLocalMatch(c);
    EXPECT_EQ(local.score_l, real.score_l);
    EXPECT_EQ(local.score_r, real.score_r);
    EXPECT_EQ(local.cycles, real.last_time);
    EXPECT_NEAR(local.ball.x, real.ball_x, 1e-3);
    EXPECT_NEAR(local.ball.y, real.ball_y, 1e-3);
    goals += real.score_l + real.score_r;
  }
  EXPECT_GT(goals, 0) << "matches without a goal would show little";
}

}  // namespace
}  // namespace kickoff::testing
