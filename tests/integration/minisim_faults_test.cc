// Every fault switch of minisim and minisim-team does what it says, and the
// rule variants (v5 logs, compression, extra time, penalties) work.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <zlib.h>

#include <filesystem>
#include <thread>

#include "tests/support/minisim_run.h"
#include "tests/support/rcg_scan.h"

namespace kickoff::testing {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

TEST(MinisimFaultTest, ServerCrashAfterLeavesIncompleteLogs) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({"minisim::crash_after=200"}, &why)) << why;
  sim.StartTeams();
  auto st = sim.WaitServer(30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_FALSE(st->exited);
  EXPECT_EQ(st->signal, SIGABRT);
  EXPECT_EQ(sim.LastShowTime(), 200);  // flushed up to the last cycle it played
  EXPECT_EQ(sim.Rcg(), sim.LogDir() + "/incomplete.rcg");
  EXPECT_TRUE(std::filesystem::exists(sim.LogDir() + "/incomplete.rcl"));
  EXPECT_FALSE(std::filesystem::exists(sim.dir().File("results.csv")));
}

TEST(MinisimFaultTest, ServerHangAfterStopsSteppingButRuns) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({"minisim::hang_after=200"}, &why)) << why;
  sim.StartTeams();
  ASSERT_TRUE(WaitFor([&] { return sim.LastShowTime() >= 200; }, 30s));
  std::this_thread::sleep_for(1s);
  EXPECT_TRUE(sim.server().Running());
  EXPECT_EQ(sim.LastShowTime(), 200);
  sim.server().Signal(SIGTERM);
  auto st = sim.WaitServer(10s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_THAT(sim.Rcg(), HasSubstr("CYRUS2018_"));
}

TEST(MinisimFaultTest, TeamThatNeverConnectsPlaysAsNull) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({"server::connect_wait=30", "server::half_time=5"}, &why)) << why;
  sim.StartTeams({}, {"--no-connect"});
  auto st = sim.WaitServer(30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_THAT(sim.Rcg(), ::testing::EndsWith("-vs-null.rcg"));
  EXPECT_THAT(sim.ServerOut(), ::testing::Not(HasSubstr("player (HELIOS2017")));
  EXPECT_TRUE(sim.team(1).Running());  // it just sits there
  ScannedLog log = ScanRcg(sim.Rcg());
  EXPECT_EQ(CountPresent(log.shows.back(), 'r'), 0);
  EXPECT_EQ(CountPresent(log.shows.back(), 'l'), 11);
}

TEST(MinisimFaultTest, PlayersSwitchConnectsOnlyThatMany) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({"server::connect_wait=100", "server::half_time=5"}, &why)) << why;
  sim.StartTeams({}, {"--players", "5"});
  ASSERT_TRUE(sim.WaitServer(30s).has_value());
  ScannedLog log = ScanRcg(sim.Rcg());
  ASSERT_FALSE(log.shows.empty());
  for (const auto& s : log.shows) {
    EXPECT_EQ(CountPresent(s, 'r'), 5);
  }
}

TEST(MinisimFaultTest, CrashedTeamIsDisabledAndTheMatchGoesOn) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({"server::half_time=30"}, &why)) << why;
  sim.StartTeams({"--crash-after", "100"});
  auto team = sim.team(0).Wait(30s);
  ASSERT_TRUE(team.has_value());
  EXPECT_EQ(team->signal, SIGABRT);
  auto st = sim.WaitServer(30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_THAT(sim.ServerOut(), HasSubstr("A player disconnected : (CYRUS2018 1)"));
  ScannedLog log = ScanRcg(sim.Rcg());
  EXPECT_EQ(log.playmodes.back().second, "time_over");
  EXPECT_EQ(log.shows.back().time, 600);
  EXPECT_EQ(CountPresent(log.shows.back(), 'l'), 0);
  EXPECT_EQ(CountPresent(log.shows.back(), 'r'), 11);
  EXPECT_EQ(CountPresent(log.shows[50], 'l'), 11);
}

TEST(MinisimFaultTest, HungTeamEndsASynchMatchEarly) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({"server::half_time=30", "minisim::synch_timeout_ms=50"}, &why))
      << why;
  sim.StartTeams({}, {"--hang-after", "100"});
  auto st = sim.WaitServer(30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_THAT(sim.ServerErr(), HasSubstr("Waiting too long for clients! Exiting"));
  EXPECT_THAT(sim.ServerErr(), HasSubstr("Someone missed a cycle at 100"));
  ScannedLog log = ScanRcg(sim.Rcg());
  EXPECT_LT(log.shows.back().time, 600);
  EXPECT_NE(log.playmodes.back().second, "time_over");
  EXPECT_TRUE(sim.team(1).Running());  // hung, sockets open
}

TEST(MinisimFaultTest, ForkGrandchildOutlivesTheTeamAndIgnoresSigterm) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({"server::half_time=5"}, &why)) << why;
  sim.StartTeams({"--fork-grandchild"});
  ASSERT_TRUE(sim.WaitServer(30s).has_value());
  ASSERT_TRUE(sim.team(0).Wait(10s).has_value());  // the team itself left
  const pid_t group = sim.team(0).pid();
  EXPECT_TRUE(ProcessGroupAlive(group));  // its child did not
  sim.team(0).SignalGroup(SIGTERM);
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(ProcessGroupAlive(group));
  sim.team(0).SignalGroup(SIGKILL);
  EXPECT_TRUE(WaitFor([&] { return !ProcessGroupAlive(group); }, 5s));
}

TEST(MinisimFaultTest, VersionFiveCompressedLog) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer(
      {"server::half_time=5", "server::game_log_version=5", "server::game_log_compression=6"},
      &why))
      << why;
  sim.StartTeams();
  ASSERT_TRUE(sim.WaitServer(30s).has_value());
  std::string gz = FindFile(sim.LogDir(), ".rcg.gz");
  ASSERT_FALSE(gz.empty());
  gzFile f = gzopen(gz.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::string text;
  char buf[65536];
  int n;
  while ((n = gzread(f, buf, sizeof buf)) > 0) {
    text.append(buf, static_cast<size_t>(n));
  }
  gzclose(f);
  EXPECT_EQ(text.substr(0, 5), "ULG5\n");
  EXPECT_THAT(text, HasSubstr("(show 100 "));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("(fp ")));
  // 11 counters in v5.
  EXPECT_THAT(text, ::testing::ContainsRegex("\\(c [0-9]+( [0-9]+){10}\\)\\)"));
  EXPECT_THAT(text, ::testing::Not(::testing::ContainsRegex("\\(c [0-9]+( [0-9]+){11}\\)\\)")));
}

TEST(MinisimFaultTest, DrawGoesToExtraTimeAndPenalties) {
  Sim sim;
  std::string why;
  // Halves of 20 cycles: no goal can be scored from the kick-off.
  ASSERT_TRUE(sim.StartServer({"server::half_time=2", "server::extra_half_time=2",
                               "server::nr_extra_halfs=2", "server::penalty_shoot_outs=true"},
                              &why))
      << why;
  sim.StartTeams();
  ASSERT_TRUE(sim.WaitServer(60s).has_value());
  std::string rcl = ReadFile(sim.Rcl());
  EXPECT_THAT(rcl, HasSubstr("(referee time_extended)"));
  EXPECT_THAT(rcl, ::testing::ContainsRegex("\\(referee penalty_(winner_[lr]|draw)\\)"));
  ScannedLog log = ScanRcg(sim.Rcg());
  // The final team record carries scored and missed penalties per side.
  ASSERT_FALSE(log.teams.empty());
  int t, ls, rs, lps, lpm, rps, rpm;
  char ln[32], rn[32];
  ASSERT_EQ(std::sscanf(log.teams.back().c_str(), "(team %d %31s %31s %d %d %d %d %d %d)", &t, ln,
                        rn, &ls, &rs, &lps, &lpm, &rps, &rpm),
            9)
      << log.teams.back();
  EXPECT_EQ(ls, 0);
  EXPECT_EQ(rs, 0);
  EXPECT_GE(lps + lpm, 3);
  EXPECT_THAT(sim.Rcg(), ::testing::EndsWith("-CYRUS2018_0_" + std::to_string(lps) +
                                             "-vs-HELIOS2017_0_" + std::to_string(rps) + ".rcg"));
  EXPECT_THAT(ReadFile(sim.dir().File("results.csv")),
              HasSubstr(", 0, 0, " + std::to_string(lps + lpm) + ", " + std::to_string(rps + rpm) +
                        ", " + std::to_string(lps) + ", " + std::to_string(rps) + ", NULL\n"));
}

TEST(MinisimFaultTest, NormalModeStepsEveryHundredMilliseconds) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer(
      {"server::synch_mode=false", "server::half_time=1", "server::kick_off_wait=3"}, &why))
      << why;
  auto start = std::chrono::steady_clock::now();
  sim.StartTeams();
  ASSERT_TRUE(sim.WaitServer(30s).has_value());
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ScannedLog log = ScanRcg(sim.Rcg());
  ASSERT_FALSE(log.shows.empty());
  EXPECT_EQ(log.shows.back().time, 20);
  // 20 cycles plus two kick-off waits of 3 steps and the connection, at 100 ms a step.
  EXPECT_GE(seconds, 2.4);
  EXPECT_LT(seconds, 10.0);
}

}  // namespace
}  // namespace kickoff::testing
