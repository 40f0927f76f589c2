// minisim and minisim-team as outside programs: real processes on loopback,
// real UDP, real logs.
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

#include "analysis/match_summary.h"
#include "analysis/rcl_reader.h"
#include "tests/support/minisim_run.h"
#include "tests/support/rcg_scan.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Long on purpose: one whole match on loopback and every file it leaves
// checked in turn.
TEST(MinisimTest, FullMatchOnLoopback) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({}, &why)) << why;
  sim.StartTeams();
  auto st = sim.WaitServer(60s);
  ASSERT_TRUE(st.has_value()) << "match did not end";
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0) << sim.ServerErr();
  EXPECT_TRUE(sim.team(0).Wait(10s).has_value());
  EXPECT_TRUE(sim.team(1).Wait(10s).has_value());

  const std::string rcg = sim.Rcg();
  ASSERT_FALSE(rcg.empty());
  ScannedLog log = ScanRcg(rcg);
  EXPECT_EQ(log.header, "ULG6");
  EXPECT_EQ(log.bad_lines, 0);
  // Every cycle of both halves; no show at 3000 (half time), one at 6000.
  std::set<int> times;
  for (const auto& s : log.shows) {
    times.insert(s.time);
    EXPECT_EQ(CountPresent(s, 'l'), 11) << "at " << s.time;
    EXPECT_EQ(CountPresent(s, 'r'), 11) << "at " << s.time;
  }
  for (int t = 1; t <= 6000; ++t) {
    EXPECT_EQ(times.count(t), t == 3000 ? 0u : 1u) << "cycle " << t;
  }
  EXPECT_EQ(log.playmodes.back().second, "time_over");
  EXPECT_EQ(log.playmodes.back().first, 6000);

  // Scores: goals in the playmode records = the last team record = file name = CSV.
  int goals_l = 0, goals_r = 0;
  for (const auto& [t, m] : log.playmodes) {
    goals_l += m == "goal_l";
    goals_r += m == "goal_r";
  }
  std::string final_team = "(team 6000 CYRUS2018 HELIOS2017 " + std::to_string(goals_l) + " " +
                           std::to_string(goals_r) + ")";
  EXPECT_EQ(log.teams.back(), final_team);
  std::string tail = "-CYRUS2018_" + std::to_string(goals_l) + "-vs-HELIOS2017_" +
                     std::to_string(goals_r) + ".rcg";
  EXPECT_THAT(rcg, ::testing::EndsWith(tail));
  EXPECT_THAT(ReadFile(sim.dir().File("results.csv")),
              HasSubstr("\"CYRUS2018\", \"HELIOS2017\", NULL, NULL, " + std::to_string(goals_l) +
                        ", " + std::to_string(goals_r) + ", NULL, NULL, NULL, NULL, NULL\n"));
  EXPECT_THAT(sim.ServerOut(),
              HasSubstr("Score: " + std::to_string(goals_l) + " - " + std::to_string(goals_r)));
  ASSERT_FALSE(log.msgs.empty());
  EXPECT_THAT(log.msgs.back(), HasSubstr("CYRUS2018_" + std::to_string(goals_l) +
                                         "-vs-HELIOS2017_" + std::to_string(goals_r) + ")\""));

  // The project's reader takes it unchanged, strictly.
  analysis::SummaryBuilder summary;
  ASSERT_TRUE(analysis::ReadRcg(rcg, summary, {.strict = true}).ok());
  EXPECT_EQ(summary.summary().left_score, goals_l);
  EXPECT_EQ(summary.summary().right_score, goals_r);
  EXPECT_EQ(summary.summary().present_at_end, (std::array<int, 2>{11, 11}));
  EXPECT_TRUE(summary.summary().time_over);

  // Both teams pass the ball around.
  std::array<int, 2> passes = CountPasses(log);
  EXPECT_GT(passes[0], 100);
  EXPECT_GT(passes[1], 100);

  // The text log has the commands and the referee.
  std::string rcl = ReadFile(sim.Rcl());
  EXPECT_THAT(rcl, HasSubstr("\tRecv CYRUS2018_1: (init CYRUS2018 (version 18) (goalie))\n"));
  EXPECT_THAT(rcl, HasSubstr("\t(referee kick_off_l)\n"));
  EXPECT_THAT(rcl, HasSubstr("\t(referee time_up)\n"));
  EXPECT_THAT(rcl, ::testing::ContainsRegex("\tRecv HELIOS2017_[0-9]+: \\(kick "));
  struct Count : analysis::RclHandler {
    int recv = 0, referee = 0;
    void OnRecv(const analysis::RclRecv&) override { ++recv; }
    void OnReferee(int, int, std::string_view) override { ++referee; }
  } count;
  ASSERT_TRUE(analysis::ReadRcl(sim.Rcl(), count, {.strict = true}).ok());
  EXPECT_GT(count.recv, 6000 * 22);  // every player, every cycle
  EXPECT_GT(count.referee, 3);
  // RCSS_CONF_DIR was used, nothing else.
  EXPECT_TRUE(std::filesystem::exists(sim.dir().File("conf/server.conf")));
}

TEST(MinisimTest, SameSeedsGiveTheSameLog) {
  std::string logs[2];
  std::vector<std::unique_ptr<Sim>> sims;
  for (int i = 0; i < 2; ++i) {
    sims.push_back(std::make_unique<Sim>());
    std::string why;
    ASSERT_TRUE(sims[i]->StartServer({"server::half_time=60"}, &why)) << why;
    sims[i]->StartTeams();
  }
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(sims[i]->WaitServer(60s).has_value());
    std::string text = ReadFile(sims[i]->Rcg());
    // Drop what differs by design: ports and directories in server_param,
    // the date in the result msg.
    std::string kept;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("(server_param", 0) != 0 && line.rfind("(msg", 0) != 0) {
        kept += line + "\n";
      }
    }
    logs[i] = kept;
  }
  EXPECT_GT(logs[0].size(), 1000000u);
  EXPECT_TRUE(logs[0] == logs[1]) << "the two logs differ";
}

TEST(MinisimTest, UnknownOptionExitsOne) {
  TempDir dir;
  Subprocess p({BinaryPath("minisim"), "server::no_such_option=1"}, dir.path(), dir.File("o"),
               dir.File("e"), {{"RCSS_CONF_DIR", dir.File("conf")}});
  auto st = p.Wait(10s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 1);
  EXPECT_THAT(ReadFile(dir.File("e")),
              HasSubstr("'server' has no parameter called 'no_such_option'"));

  // Without '=' the value is not taken, as in rcssserver.
  Subprocess q({BinaryPath("minisim"), "-server::port", "7000"}, dir.path(), dir.File("o2"),
               dir.File("e2"), {{"RCSS_CONF_DIR", dir.File("conf")}});
  ASSERT_TRUE(q.Wait(10s).has_value());
  EXPECT_EQ(q.Wait(0ms)->code, 1);
  EXPECT_THAT(ReadFile(dir.File("e2")), HasSubstr("'=' expected"));
}

TEST(MinisimTest, PortInUseExitsOneNamingThePort) {
  Sim sim;
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(sim.port() + 1));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  Subprocess p(sim.ServerArgs({}), sim.dir().path(), sim.dir().File("o"), sim.dir().File("e"),
               {{"RCSS_CONF_DIR", sim.dir().File("conf")}});
  auto st = p.Wait(10s);
  ::close(fd);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 1);
  EXPECT_THAT(
      ReadFile(sim.dir().File("e")),
      HasSubstr("Error initializing sockets: port=" + std::to_string(sim.port() + 1) + "."));
}

TEST(MinisimTest, SigtermFinishesAndRenamesLogs) {
  Sim sim;
  std::string why;
  ASSERT_TRUE(sim.StartServer({}, &why)) << why;
  sim.StartTeams();
  ASSERT_TRUE(WaitFor([&] { return sim.LastShowTime() > 500; }, 30s));
  sim.server().Signal(SIGTERM);
  auto st = sim.WaitServer(10s);
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0);
  EXPECT_THAT(sim.ServerOut(), HasSubstr("Server Killed. Exiting..."));
  std::string rcg = sim.Rcg();
  EXPECT_THAT(rcg, HasSubstr("-vs-HELIOS2017_"));
  ScannedLog log = ScanRcg(rcg);
  EXPECT_LT(log.shows.back().time, 6000);
  EXPECT_NE(log.playmodes.back().second, "time_over");
  EXPECT_THAT(ReadFile(sim.dir().File("results.csv")), HasSubstr("\"CYRUS2018\", \"HELIOS2017\""));
}

}  // namespace
}  // namespace kickoff::testing
