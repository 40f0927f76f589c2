// The worker's match runner against minisim and minisim-team as real
// processes: outcomes, evidence, ports, and that nothing survives a match.
#include "worker/match_runner.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "analysis/match_summary.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "worker/worker_loop.h"

namespace kickoff::worker {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;
using kickoff::testing::BinaryPath;
using kickoff::testing::TempDir;

TeamSpec Team(const std::string& name, const std::string& team_name, const std::string& style,
              std::vector<std::string> extra = {}) {
  TeamSpec t;
  t.name = name;
  t.team_name = team_name;
  t.argv = {"minisim-team", "-h",      "{host}", "-p",     "{port}", "-t",
            "{team_name}",  "--style", style,    "--seed", "{seed}"};
  t.argv.insert(t.argv.end(), extra.begin(), extra.end());
  return t;
}

class MatchRunnerTest : public ::testing::Test {
 protected:
  MatchRunnerTest()
      : launcher_(BinaryPath("")),
        // Blocks in 33000-37999; the simulator tests' own servers use 20000-29999.
        ports_(33000 + static_cast<int>(getpid() % 150) * 30, 38000, dir_.File("locks")) {}

  MatchJob Job(std::vector<std::string> left_extra = {},
               std::vector<std::string> right_extra = {}) {
    MatchJob job;
    job.match.index = 0;
    job.match.left = "Cyrus2018";
    job.match.right = "Helios2017";
    job.match.seed = 11;
    job.left = Team("Cyrus2018", "CYRUS2018", "cyrus2018", left_extra);
    job.right = Team("Helios2017", "HELIOS2017", "helios2017", right_extra);
    job.server.name = "minisim";
    job.server.binary = BinaryPath("minisim");
    job.server.options = {{"server::auto_mode", true},
                          {"server::synch_mode", true},
                          {"server::connect_wait", 600},
                          {"server::kick_off_wait", 20},
                          {"server::game_over_wait", 1},
                          {"server::nr_extra_halfs", 0},
                          {"server::penalty_shoot_outs", false},
                          {"CSVSaver::save", true},
                          {"server::half_time", 5}};
    job.limits.stall_seconds = 2;
    job.run_dir = dir_.File("run" + std::to_string(runs_++));
    return job;
  }

  MatchReport Run(const MatchJob& job, RunnerOptions opts = {}) {
    opts.connect_timeout = 3s;
    opts.kill_grace = 500ms;
    MatchRunner runner(launcher_, ports_, nullptr, opts);
    std::atomic<bool> cancel{false};
    return runner.Run(job, cancel);
  }

  // No process of the match is left: every pgid the report's argv started is gone.
  void ExpectNothingLeft(const MatchJob& job) {
    // Every process of the match ran with RCSS_CONF_DIR pointing into run_dir.
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      std::ifstream env(e.path() / "environ", std::ios::binary);
      std::string s((std::istreambuf_iterator<char>(env)), std::istreambuf_iterator<char>());
      EXPECT_EQ(s.find("RCSS_CONF_DIR=" + job.run_dir + "/conf"), std::string::npos)
          << "process " << e.path().filename() << " of the match is still alive";
    }
  }

  TempDir dir_;
  PosixLauncher launcher_;
  PortAllocator ports_;
  int runs_ = 0;
};

TEST_F(MatchRunnerTest, CompletedMatchWithScoreEvidenceAndArtifacts) {
  MatchJob job = Job();
  MatchReport r = Run(job);
  ASSERT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_TRUE(r.have_score);
  EXPECT_EQ(r.validity["present_at_kick_off"], nlohmann::json::array({11, 11}));
  EXPECT_EQ(r.validity["present_at_end"], nlohmann::json::array({11, 11}));
  EXPECT_EQ(r.validity["csv_agrees"], true);
  EXPECT_EQ(r.validity["last_cycle"], 100);
  EXPECT_EQ(r.exit_status["server"], "exit 0");
  EXPECT_THAT(r.provenance["server_version"].get<std::string>(), HasSubstr("minisim"));
  EXPECT_THAT(r.provenance["seeds"].dump(), HasSubstr("Using given Hetero Player Seed: 11"));
  EXPECT_EQ(r.provenance["programs"]["left"][0]["sha256"].get<std::string>().size(), 64u);
  EXPECT_THAT(r.provenance["argv"]["server"].dump(), HasSubstr("player::random_seed=11"));
  EXPECT_TRUE(r.timings.contains("kick_off_at_ms"));
  std::vector<std::string> names;
  for (const auto& a : r.artifacts) {
    names.push_back(a.name);
    EXPECT_TRUE(std::filesystem::exists(a.path)) << a.path;
  }
  EXPECT_THAT(names, ::testing::IsSupersetOf(
                         {"game.rcg.gz", "text.rcl.gz", "server.stdout", "left.stderr"}));
  // The compressed log reads back with the same score.
  auto s = analysis::SummarizeRcg(job.run_dir + "/artifacts/game.rcg.gz");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->left_score, r.left_score);
  EXPECT_EQ(s->left_name, "CYRUS2018");
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, TeamThatNeverConnectsIsTeamFailed) {
  MatchJob job = Job({"--no-connect"});
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kTeamFailed);
  EXPECT_THAT(r.detail, HasSubstr("left team Cyrus2018 did not connect"));
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, FivePlayersMakeAnInvalidMatch) {
  MatchJob job = Job({}, {"--players", "5"});
  job.server.options["server::connect_wait"] = 50;
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kInvalid) << r.detail;
  EXPECT_EQ(r.validity["present_at_kick_off"], nlohmann::json::array({11, 5}));
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, TeamCrashIsTeamFailedWithEvidence) {
  MatchJob job = Job({"--crash-after", "40"});
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kTeamFailed) << r.detail;
  EXPECT_THAT(r.detail, HasSubstr("left team Cyrus2018 died during the match (signal 6"));
  EXPECT_EQ(r.validity["present_at_end"], nlohmann::json::array({0, 11}));
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, HungTeamIsTeamFailed) {
  MatchJob job = Job({}, {"--hang-after", "40"});
  job.server.options["minisim::synch_timeout_ms"] = 50;
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kTeamFailed) << r.detail;
  EXPECT_THAT(r.detail, HasSubstr("a team stopped answering"));
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, HungServerIsStalled) {
  MatchJob job = Job();
  job.server.options["minisim::hang_after"] = 40;
  job.server.options["server::half_time"] = 300;
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kStalled) << r.detail;
  EXPECT_TRUE(r.have_score);  // the renamed partial log (the server took the TERM)
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, CrashedServerIsServerFailedAndKeepsItsLog) {
  MatchJob job = Job();
  job.server.options["minisim::crash_after"] = 40;
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kServerFailed) << r.detail;
  EXPECT_THAT(r.detail, HasSubstr("signal 6"));
  EXPECT_EQ(r.validity["last_cycle"], 40);
  bool has_log = false;
  for (const auto& a : r.artifacts) {
    has_log |= a.name == "game.rcg.gz";
  }
  EXPECT_TRUE(has_log);
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, GrandchildThatIgnoresSigtermDoesNotSurvive) {
  MatchJob job = Job({"--fork-grandchild"});
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, DeadlineKillsAMatchThatTakesTooLong) {
  MatchJob job = Job();
  job.server.options["server::synch_mode"] = false;  // 100 ms a cycle: 10 s
  job.limits.match_seconds = 2;
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kTimeout) << r.detail;
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, HeldPortIsSkipped) {
  // Something else holds the coach port of the first block.
  PortAllocator ports(38000, 38030, dir_.File("locks2"));
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(38001);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  MatchRunner runner(launcher_, ports, nullptr, {});
  std::atomic<bool> cancel{false};
  MatchReport r = runner.Run(Job(), cancel);
  ::close(fd);
  EXPECT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_GE(r.port, 38003);  // not the block with the held port
  EXPECT_LT(r.port, 38030);
}

TEST_F(MatchRunnerTest, ServerThatFindsItsPortTakenIsRetriedElsewhere) {
  // A server wrapper that, the first time, fails the way rcssserver does
  // when its port is taken.
  std::string marker = dir_.File("failed-once");
  std::string script =
      dir_.Write("flaky-server.sh",
                 "#!/bin/sh\nif [ ! -e " + marker + " ]; then touch " + marker +
                     "; echo 'Error initializing sockets: port=1. Address already in use' >&2; "
                     "exit 1; fi\nexec " +
                     BinaryPath("minisim") + " \"$@\"\n");
  std::filesystem::permissions(script, std::filesystem::perms::owner_all);
  MatchJob job = Job();
  job.server.binary = script;
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(r.provenance["port_retries"], 1);
}

TEST_F(MatchRunnerTest, MissingProgramIsSpawnFailed) {
  MatchJob job = Job();
  job.right.argv[0] = "no-such-team-binary";
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kSpawnFailed);
  EXPECT_THAT(r.detail, HasSubstr("no-such-team-binary: not found"));
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, ProfileAndTeamEnvironmentsReachTheirProcesses) {
  // The server is a wrapper that needs a variable only the profile sets; the
  // left team one that needs the team's; {env:NAME} comes from the worker.
  const std::string server =
      dir_.Write("server.sh",
                 "#!/bin/sh\n[ \"$KICKOFF_SERVER_MARK\" = from-profile ] || exit 7\n"
                 "echo \"$KICKOFF_SERVER_DIR\" > \"$KICKOFF_SERVER_DIR/server-env\"\n"
                 "exec " +
                     BinaryPath("minisim") + " \"$@\"\n");
  const std::string team =
      dir_.Write("team.sh",
                 "#!/bin/sh\necho \"$KICKOFF_TEAM_MARK\" > \"$KICKOFF_TEAM_FILE\"\n"
                 "exec " +
                     BinaryPath("minisim-team") + " \"$@\"\n");
  for (const std::string& f : {server, team}) {
    std::filesystem::permissions(f, std::filesystem::perms::owner_all);
  }
  ::setenv("KICKOFF_TEST_WORKER_VALUE", "worker-side", 1);
  MatchJob job = Job();
  job.server.binary = "{env:KICKOFF_TEST_SERVER_DIR}/server.sh";
  ::setenv("KICKOFF_TEST_SERVER_DIR", dir_.path().c_str(), 1);
  job.server.env = {{"KICKOFF_SERVER_MARK", "from-profile"}, {"KICKOFF_SERVER_DIR", "{run_dir}"}};
  job.left.argv[0] = team;
  job.left.env = {{"KICKOFF_TEAM_MARK", "{team_name} {side} {env:KICKOFF_TEST_WORKER_VALUE}"},
                  {"KICKOFF_TEAM_FILE", "{run_dir}/team-env"}};
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(kickoff::testing::ReadFile(job.run_dir + "/team-env"), "CYRUS2018 l worker-side\n");
  EXPECT_EQ(kickoff::testing::ReadFile(job.run_dir + "/server-env"), job.run_dir + "\n");
  EXPECT_EQ(r.provenance["programs"]["server"][0]["path"], dir_.path() + "/server.sh");
  // What the wrapper exec'd was seen running, and is named too.
  std::vector<std::string> server_programs;
  for (const auto& p : r.provenance["programs"]["server"]) {
    server_programs.push_back(p["path"]);
  }
  EXPECT_THAT(server_programs, ::testing::Contains(BinaryPath("minisim")));

  ::unsetenv("KICKOFF_TEST_WORKER_VALUE");
  MatchJob unset = job;
  unset.run_dir = dir_.File("run-unset");
  r = Run(unset);
  EXPECT_EQ(r.outcome, MatchOutcome::kSpawnFailed);
  EXPECT_EQ(r.detail,
            "left team Cyrus2018: env KICKOFF_TEAM_MARK: environment variable "
            "KICKOFF_TEST_WORKER_VALUE is not set on this worker");
  ExpectNothingLeft(unset);
  ::unsetenv("KICKOFF_TEST_SERVER_DIR");
  unset.run_dir = dir_.File("run-unset-server");
  r = Run(unset);
  EXPECT_EQ(r.outcome, MatchOutcome::kSpawnFailed);
  EXPECT_EQ(r.detail,
            "server profile minisim: environment variable KICKOFF_TEST_SERVER_DIR is not "
            "set on this worker");
}

TEST_F(MatchRunnerTest, ADetachingTeamsCpuCountsEveryProcessItLeftRunning) {
  // A start script in the helios-base manner: players in the background (and
  // here a busy helper), then exit at once.
  const std::string script =
      dir_.Write("start.sh", "#!/bin/sh\n(i=0; while [ $i -lt 400000 ]; do i=$((i+1)); done) &\n" +
                                 BinaryPath("minisim-team") + " \"$@\" &\nexit 0\n");
  std::filesystem::permissions(script, std::filesystem::perms::owner_all);
  MatchJob job = Job();
  job.left.argv[0] = script;
  job.left.detaches = true;
  MatchReport r = Run(job);
  ASSERT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  const double left = r.provenance["cpu_seconds"]["left"].get<double>();
  const double right = r.provenance["cpu_seconds"]["right"].get<double>();
  // The helper's loop alone takes a good part of a CPU-second; the script by itself a few ms.
  EXPECT_GT(left, right + 0.1) << r.provenance["cpu_seconds"].dump();
  std::vector<std::string> programs;
  for (const auto& p : r.provenance["programs"]["left"]) {
    programs.push_back(p["path"]);
    EXPECT_EQ(p["sha256"].get<std::string>().size(), 64u);
  }
  ASSERT_FALSE(programs.empty());
  EXPECT_EQ(programs[0], script);
  EXPECT_THAT(programs, ::testing::Contains(BinaryPath("minisim-team")));
  ExpectNothingLeft(job);
}

// A team that stays after the server has exited: its player, then a script
// that goes on for a while.
TEST_F(MatchRunnerTest, TeamsStillThereOnceTheLogsAreClosedAreStopped) {
  const std::string script = dir_.Write(
      "linger.sh", "#!/bin/sh\n" + BinaryPath("minisim-team") + " \"$@\"\nsleep 0.5\nexit 0\n");
  std::filesystem::permissions(script, std::filesystem::perms::owner_all);
  MatchJob job = Job();
  job.left.argv[0] = script;
  MatchReport stopped = Run(job);
  ASSERT_EQ(stopped.outcome, MatchOutcome::kCompleted) << stopped.detail;
  EXPECT_EQ(stopped.timings["after_exit"]["teams_stopped"], nlohmann::json::array({"left"}));
  EXPECT_EQ(stopped.exit_status["left"], "signal 15 (Terminated)");
  EXPECT_EQ(stopped.exit_status["right"], "exit 0");
  // Stopped, not waited for: well before the script's half second is over.
  EXPECT_LT(stopped.timings["after_exit"]["processes_gone_ms"].get<int64_t>(), 400);
  ExpectNothingLeft(job);

  // Given the time, the same team leaves by itself.
  MatchJob again = Job();
  again.left.argv[0] = script;
  RunnerOptions patient;
  patient.leave_grace = 5s;
  MatchReport left = Run(again, patient);
  ASSERT_EQ(left.outcome, MatchOutcome::kCompleted) << left.detail;
  EXPECT_EQ(left.timings["after_exit"]["teams_stopped"], nlohmann::json::array());
  EXPECT_EQ(left.exit_status["left"], "exit 0");
  EXPECT_GE(left.timings["after_exit"]["teams_left_ms"].get<int64_t>(), 400);
  ExpectNothingLeft(again);
}

TEST_F(MatchRunnerTest, ATeamWhoseWorkingDirectoryIsMissingIsTeamFailed) {
  MatchJob job = Job();
  job.right.working_dir = dir_.File("no-such-team-dir");
  MatchReport r = Run(job);
  EXPECT_EQ(r.outcome, MatchOutcome::kTeamFailed);
  EXPECT_EQ(r.detail, "right team Helios2017: its working directory " +
                          dir_.File("no-such-team-dir") + " does not exist on this worker");
  ExpectNothingLeft(job);
}

TEST_F(MatchRunnerTest, ProcessesRunOnTheCpusTheyAreGiven) {
  const std::vector<int> allowed = AllowedCpus();
  ASSERT_FALSE(allowed.empty());
  const int cpu = allowed.back();
  ProcessSpec spec;
  spec.argv = {"/usr/bin/grep", "Cpus_allowed_list", "/proc/self/status"};
  spec.stdout_path = dir_.File("affinity.txt");
  spec.cpus = {cpu};
  auto p = launcher_.Launch(spec);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  while (!(*p)->Poll()) {
    std::this_thread::sleep_for(10ms);
  }
  std::ifstream in(spec.stdout_path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "Cpus_allowed_list:\t" + std::to_string(cpu));

  spec.cpus = {CPU_SETSIZE + 1};
  EXPECT_FALSE(launcher_.Launch(spec).ok());

  // A pinned match completes and says where it ran.
  MatchJob job = Job();
  job.cpus = {cpu};
  MatchReport r = Run(job);
  ASSERT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(r.provenance["cpus"], nlohmann::json::array({cpu}));
  ExpectNothingLeft(job);
}

// The scheduling policy (field 41 of /proc/PID/stat) of a process that the
// launched shell starts: the policy is inherited.
int PolicyOfAGrandchild(PosixLauncher& launcher, const std::string& out, bool batch) {
  ProcessSpec spec;
  spec.argv = {"/bin/sh", "-c", "cat /proc/self/stat; true"};
  spec.stdout_path = out;
  spec.batch_scheduling = batch;
  auto p = launcher.Launch(spec);
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  if (!p.ok()) {
    return -1;
  }
  while (!(*p)->Poll()) {
    std::this_thread::sleep_for(10ms);
  }
  std::ifstream in(out);
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));  // field 3 on
  std::string f;
  for (int i = 3; i <= 41 && fields >> f; ++i) {
  }
  return std::stoi(f);
}

TEST_F(MatchRunnerTest, SynchMatchesRunUnderSchedBatchAndSayWhatTheyGot) {
  EXPECT_EQ(PolicyOfAGrandchild(launcher_, dir_.File("batch.txt"), true), SCHED_BATCH);
  EXPECT_EQ(PolicyOfAGrandchild(launcher_, dir_.File("normal.txt"), false), SCHED_OTHER);
  const nlohmann::json batch = {{"server", "batch"}, {"left", "batch"}, {"right", "batch"}};
  const nlohmann::json normal = {{"server", "normal"}, {"left", "normal"}, {"right", "normal"}};

  MatchJob job = Job();
  MatchReport r = Run(job);
  ASSERT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(r.provenance["scheduling"], batch);

  RunnerOptions off;
  off.batch_scheduling = false;
  job = Job();
  r = Run(job, off);
  ASSERT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(r.provenance["scheduling"], normal);

  // Real time (10 ms steps here): a late wakeup would cost a team its cycle.
  job = Job();
  job.server.options["server::synch_mode"] = false;
  job.server.options["server::simulator_step"] = 10;
  job.server.options["server::half_time"] = 1;
  r = Run(job);
  ASSERT_EQ(r.outcome, MatchOutcome::kCompleted) << r.detail;
  EXPECT_EQ(r.provenance["scheduling"], normal);
  ExpectNothingLeft(job);
}

TEST(SlotCpusTest, EachSlotGetsAnEqualContiguousShare) {
  const std::vector<int> four = {0, 1, 2, 3};
  EXPECT_EQ(SlotCpus(four, 2, 0), (std::vector<int>{0, 1}));
  EXPECT_EQ(SlotCpus(four, 2, 1), (std::vector<int>{2, 3}));
  EXPECT_EQ(SlotCpus(four, 3, 0), (std::vector<int>{0}));
  EXPECT_EQ(SlotCpus(four, 3, 2), (std::vector<int>{2, 3}));
  EXPECT_EQ(SlotCpus({4, 6}, 2, 1), (std::vector<int>{6}));
  EXPECT_TRUE(SlotCpus(four, 1, 0).empty());  // one slot: the worker's CPUs
  EXPECT_TRUE(SlotCpus(four, 5, 0).empty());  // more slots than CPUs: no pinning
  EXPECT_TRUE(SlotCpus(four, 2, 2).empty());
}

TEST(GroupReaperTest, KillsTheMatchGroupsWhenTheWorkerIsSigkilled) {
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  pid_t worker = fork();
  if (worker == 0) {
    // The "worker": a reaper and one long-running match process.
    GroupReaper reaper;
    if (!reaper.Start().ok()) {
      _exit(1);
    }
    PosixLauncher launcher("");
    auto proc = launcher.Launch({{"/bin/sleep", "60"}, "", {}, "", "", {}});
    if (!proc.ok()) {
      _exit(2);
    }
    reaper.Add((*proc)->pid());
    pid_t pgid = (*proc)->pid();
    (void)!write(p[1], &pgid, sizeof pgid);
    pause();
    _exit(0);
  }
  close(p[1]);
  pid_t pgid = 0;
  ASSERT_EQ(read(p[0], &pgid, sizeof pgid), static_cast<ssize_t>(sizeof pgid));
  ASSERT_TRUE(ProcessGroupHasMembers(pgid));
  kill(worker, SIGKILL);
  int st;
  waitpid(worker, &st, 0);
  EXPECT_TRUE(kickoff::testing::WaitFor([&] { return !ProcessGroupHasMembers(pgid); }, 5s))
      << "the match process outlived its worker";
  kill(-pgid, SIGKILL);
}

}  // namespace
}  // namespace kickoff::worker
