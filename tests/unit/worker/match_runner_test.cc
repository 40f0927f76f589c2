// The match runner's phases on a fake launcher and a fake clock: every way a
// match can end, in no time. tests/integration/match_runner_test.cc runs the
// same runner on real minisim processes.
#include "worker/match_runner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/support/fake_launcher.h"
#include "tests/support/rcg_builder.h"
#include "tests/support/temp_dir.h"

namespace kickoff::worker {
namespace {

using kickoff::testing::FakeClock;
using kickoff::testing::FakeLauncher;
using kickoff::testing::FakeProgram;
using kickoff::testing::RcgBuilder;
using kickoff::testing::TempDir;
using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

void Append(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::app | std::ios::binary) << text;
}

struct Game {
  int left_score = 2, right_score = 1;
  int left_players = 11;  // present all game
  bool time_over = true;
};

// A game log of a few cycles with the given score and players.
std::string GameLog(const Game& g) {
  RcgBuilder b(5, "CYRUS2018", "HELIOS2017");
  for (int i = g.left_players; i < 11; ++i) {
    b.player(RcgBuilder::L(i + 1)).state = 0;
  }
  b.PlayMode("kick_off_l");
  for (int t = 0; t < 20; ++t) {
    b.Show();
  }
  b.Score(g.left_score, g.right_score);
  if (g.time_over) {
    b.PlayMode("time_over");
  }
  b.Show();
  return b.text();
}

// A server that writes its game log at once, then, after the match's
// `plays` on the clock, renames it as rcssserver does and exits `exit`.
FakeProgram Server(Game g = {}, std::chrono::milliseconds plays = 600s,
                   ProcessExit exit = {true, 0, 0, 30, 2}) {
  FakeProgram p;
  p.on_start = [g](const ProcessSpec& s) {
    const std::string dir = FakeLauncher::RunDirOf(s);
    Append(dir + "/logs/incomplete.rcg", GameLog(g));
    Append(dir + "/logs/incomplete.rcl", "0,0\tRecv CYRUS2018_1: (init CYRUS2018)\n");
    Append(s.stdout_path, "rcssserver-19.0.0\nSimulator Random Seed: 11\n");
  };
  p.on_exit = [](const ProcessSpec& s) {
    const std::string logs = FakeLauncher::RunDirOf(s) + "/logs/";
    std::error_code ec;
    fs::rename(logs + "incomplete.rcg", logs + "20261217-CYRUS2018_2-vs-HELIOS2017_1.rcg", ec);
    fs::rename(logs + "incomplete.rcl", logs + "20261217-CYRUS2018_2-vs-HELIOS2017_1.rcl", ec);
  };
  p.runs_for = plays;
  p.exit = exit;
  p.executables = {"/usr/local/bin/rcssserver"};
  return p;
}

// A team that runs until it is stopped.
FakeProgram Team() {
  FakeProgram p;
  p.executables = {"/opt/team/player"};
  return p;
}

class FakeMatchRunnerTest : public ::testing::Test {
 protected:
  FakeMatchRunnerTest()
      : launcher_(clock_),
        ports_(39000 + static_cast<int>(getpid() % 100) * 30, 42000, dir_.File("locks")) {
    launcher_.Script("server", {Server()});
    launcher_.Script("left", {Team()});
    launcher_.Script("right", {Team()});
  }

  MatchJob Job() {
    MatchJob job;
    job.match.left = "Cyrus2018";
    job.match.right = "Helios2017";
    job.match.seed = 11;
    job.left.name = "Cyrus2018";
    job.left.team_name = "CYRUS2018";
    job.left.argv = {"cyrus-start", "{port}"};
    job.right.name = "Helios2017";
    job.right.team_name = "HELIOS2017";
    job.right.argv = {"helios-start", "{port}"};
    job.server.name = "rcssserver";
    job.server.binary = "rcssserver";
    job.server.options = {{"server::half_time", 300}, {"server::synch_mode", true}};
    job.limits.stall_seconds = 3600;  // the fake logs do not grow
    job.run_dir = dir_.File("run" + std::to_string(runs_++));
    return job;
  }

  MatchReport Run(const MatchJob& job, bool cancelled = false) {
    RunnerOptions options;
    options.kill_grace = 5s;  // on the fake clock, as everything the runner waits for
    MatchRunner runner(launcher_, ports_, nullptr, options, clock_);
    std::atomic<bool> cancel{cancelled};
    MatchReport r = runner.Run(job, cancel);
    EXPECT_EQ(launcher_.running(), 0) << "a process of the match was not stopped";
    return r;
  }

  TempDir dir_;
  int runs_ = 0;
  FakeClock clock_;
  FakeLauncher launcher_;
  PortAllocator ports_;
};

TEST_F(FakeMatchRunnerTest, AMatchPlayedToTheEndIsCompletedWithItsScoreAndEvidence) {
  const auto start = clock_.Now();
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_TRUE(r.have_score);
  EXPECT_EQ(r.left_score, 2);
  EXPECT_EQ(r.right_score, 1);
  EXPECT_GE(clock_.Now() - start, 600s);
  EXPECT_EQ(r.validity["time_over"], true);
  EXPECT_EQ(r.validity["present_at_kick_off"], json::array({11, 11}));
  EXPECT_EQ(r.exit_status["server"], "exit 0");
  EXPECT_EQ(r.exit_status["left"], "signal 15 (Terminated)");
  EXPECT_EQ(r.timings["after_exit"]["teams_stopped"], json::array({"left", "right"}));
  EXPECT_EQ(r.provenance["server_version"], "rcssserver-19.0.0");
  EXPECT_EQ(r.provenance["seeds"], json::array({"Simulator Random Seed: 11"}));
  EXPECT_EQ(r.provenance["streamed_logs"], json({{"rcg", true}, {"rcl", true}}));
  EXPECT_EQ(r.provenance["scheduling"]["server"], "normal");
  EXPECT_EQ(r.provenance["cpu_seconds"]["server"], 32.0);
  EXPECT_EQ(r.port, r.provenance["port"]);
  // The teams started in order, on the server's port.
  std::vector<ProcessSpec> launched = launcher_.launched();
  ASSERT_EQ(launched.size(), 3u);
  EXPECT_EQ(FakeLauncher::RoleOf(launched[1]), "left");
  EXPECT_EQ(launched[1].argv, (std::vector<std::string>{"cyrus-start", std::to_string(r.port)}));
  EXPECT_EQ(FakeLauncher::RoleOf(launched[2]), "right");
  std::vector<std::string> names;
  for (const MatchArtifact& a : r.artifacts) {
    names.push_back(a.name);
  }
  EXPECT_THAT(names, ::testing::IsSupersetOf({"game.rcg.gz", "text.rcl.gz", "server.stdout"}));
}

TEST_F(FakeMatchRunnerTest, AServerThatFindsItsPortTakenIsStartedAgainOnAnotherBlock) {
  FakeProgram taken;
  taken.on_start = [](const ProcessSpec& s) {
    Append(s.stderr_path, "Error initializing sockets: Address already in use\n");
  };
  taken.runs_for = 1ms;
  taken.exit = {true, 1, 0};
  taken.listens = false;
  launcher_.Script("server", {taken, Server()});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(r.provenance["port_retries"], 1);
  std::vector<ProcessSpec> launched = launcher_.launched();
  ASSERT_EQ(launched.size(), 4u);
  EXPECT_NE(launched[0].argv, launched[1].argv);  // another port
}

TEST_F(FakeMatchRunnerTest, AServerThatExitsBeforeItListensFailsTheMatchWithItsError) {
  FakeProgram bad;
  bad.on_start = [](const ProcessSpec& s) { Append(s.stderr_path, "bad option foo\n"); };
  bad.runs_for = 1ms;
  bad.exit = {true, 2, 0};
  bad.listens = false;
  launcher_.Script("server", {bad});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kServerFailed);
  EXPECT_EQ(r.detail, "the server exited before it listened (exit 2): bad option foo");
  EXPECT_EQ(r.exit_status["server"], "exit 2");
  EXPECT_EQ(launcher_.launched().size(), 1u);
}

TEST_F(FakeMatchRunnerTest, AServerThatNeverListensIsStoppedAfterTheListenTimeout) {
  FakeProgram deaf = Server();
  deaf.listens = false;
  launcher_.Script("server", {deaf});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kServerFailed);
  EXPECT_EQ(r.detail, "the server did not bind its ports within 10000 ms");
}

TEST_F(FakeMatchRunnerTest, ATeamThatCannotBeStartedIsASpawnFailure) {
  FakeProgram missing;
  missing.launch_error = Status::NotFound("helios-start: not found");
  launcher_.Script("right", {missing});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kSpawnFailed);
  EXPECT_EQ(r.detail, "right team Helios2017: helios-start: not found");
}

TEST_F(FakeMatchRunnerTest, ALeftTeamThatExitsOrNeverConnectsFailsTheMatch) {
  // The server's log does not show the team's players.
  FakeProgram quiet = Server();
  quiet.on_start = nullptr;
  launcher_.Script("server", {quiet});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kTeamFailed);
  EXPECT_EQ(r.detail, "left team Cyrus2018 did not connect within 30 s");

  FakeProgram crashes = Team();
  crashes.runs_for = 100ms;
  crashes.exit = {false, 0, 11};
  launcher_.Script("left", {crashes});
  r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kTeamFailed);
  EXPECT_THAT(r.detail, HasSubstr("left team Cyrus2018 exited before connecting (signal 11"));
  EXPECT_THAT(r.exit_status["left"].get<std::string>(), HasSubstr("signal 11"));
}

TEST_F(FakeMatchRunnerTest, ATeamThatDiesDuringTheMatchIsNamed) {
  FakeProgram dies = Team();
  dies.runs_for = 90s;
  dies.exit = {true, 134, 0};
  launcher_.Script("right", {dies});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kTeamFailed);
  EXPECT_EQ(r.detail, "right team Helios2017 died during the match (exit 134)");
  EXPECT_TRUE(r.have_score);  // the log is still evidence
}

TEST_F(FakeMatchRunnerTest, AServerThatNeverEndsIsStoppedAtTheDeadline) {
  launcher_.Script("server", {Server({}, 100h)});
  MatchJob job = Job();
  job.limits.match_seconds = 900;
  const auto start = clock_.Now();
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kTimeout);
  EXPECT_EQ(r.detail, "no result within the deadline of 900 s");
  EXPECT_GE(clock_.Now() - start, 900s);
  EXPECT_LT(clock_.Now() - start, 905s);
  EXPECT_EQ(r.exit_status["server"], "signal 15 (Terminated)");
}

TEST_F(FakeMatchRunnerTest, ALogThatStopsGrowingAfterKickOffIsStalled) {
  launcher_.Script("server", {Server({}, 100h)});
  MatchJob job = Job();
  job.limits.stall_seconds = 5;
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kStalled);
  EXPECT_EQ(r.detail, "the game log did not grow for 5 s");
  EXPECT_TRUE(r.timings.contains("kick_off_at_ms"));
}

TEST_F(FakeMatchRunnerTest, ACancelledMatchStopsAtOnce) {
  MatchReport r = Run(Job(), true);
  EXPECT_EQ(r.outcome, MatchOutcome::kCancelled);
  EXPECT_EQ(r.detail, "cancelled");
}

TEST_F(FakeMatchRunnerTest, ProcessesThatIgnoreTermAreKilled) {
  FakeProgram stubborn = Team();
  stubborn.ignores_term = true;
  launcher_.Script("left", {stubborn});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(r.exit_status["left"], "signal 9 (Killed)");
}

TEST_F(FakeMatchRunnerTest, TheLogDecidesTheRestAShortSideOrNoTimeOver) {
  launcher_.Script("server", {Server({2, 1, 10, true})});
  MatchReport r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kInvalid);
  EXPECT_EQ(r.detail, "players present at kick-off 10+11, at the end 10+11");

  launcher_.Script("server", {Server({0, 0, 11, false})});
  r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kServerFailed);
  EXPECT_THAT(r.detail, HasSubstr("without time_over"));

  launcher_.Script("server", {Server({}, 600s, {false, 0, 6})});
  r = Run(Job());
  EXPECT_EQ(r.outcome, MatchOutcome::kServerFailed);
  EXPECT_THAT(r.detail, HasSubstr("the server ended with signal 6"));
}

}  // namespace
}  // namespace kickoff::worker
