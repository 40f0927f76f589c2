// kickoffd and kickoff-worker processes together on loopback: a batch from
// submission to the last result, and a worker SIGKILLed in the middle of a match.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "analysis/dataset_writer.h"
#include "analysis/line_reader.h"
#include "analysis/match_summary.h"
#include "cli/api_commands.h"
#include "client/api_client.h"
#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "trainer/predict.h"
#include "worker/port_allocator.h"
#include "worker/process.h"
#include "worker/worker_loop.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

TEST(WorkerE2eTest, TwentyMatchesOnTwoWorkersOfTwoSlots) {
  Cluster c(10);
  const int64_t batch = c.Submit(5, 5);  // 2 pairings x 5 rounds x 2 sides, 100-cycle matches
  c.StartWorker("w1", 2);
  c.StartWorker("w2", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 180s)) << c.Show(batch).dump();
  json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 20u);
  struct Span {
    int port;
    int64_t start, end;
  };
  std::vector<Span> spans;
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["outcome"], "completed") << m.dump();
    EXPECT_EQ(m["attempts"], 1) << m.dump();
    ASSERT_TRUE(m.contains("port"));
    spans.push_back({m["port"].get<int>(), m["timings"]["started_at_ms"].get<int64_t>(),
                     m["timings"]["ended_at_ms"].get<int64_t>()});
  }
  // No two matches that overlapped in time shared a port.
  for (size_t i = 0; i < spans.size(); ++i) {
    for (size_t j = i + 1; j < spans.size(); ++j) {
      bool overlap = spans[i].start < spans[j].end && spans[j].start < spans[i].end;
      EXPECT_FALSE(overlap && spans[i].port == spans[j].port) << "port " << spans[i].port;
    }
  }
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(WorkerE2eTest, SigkilledWorkerTakesItsMatchWithItAndAnotherFinishesIt) {
  Cluster c(3);
  const int64_t batch = c.Submit(1, 300);  // 4 full-length matches
  Subprocess& victim = c.StartWorker("victim", 1);
  ASSERT_TRUE(
      WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/victim")) >= 3; }, 20s));
  std::this_thread::sleep_for(500ms);  // in the middle of the match
  victim.Signal(SIGKILL);
  ASSERT_TRUE(victim.Wait(5s).has_value());
  EXPECT_TRUE(WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/victim")) == 0; }, 5s))
      << "a process of the killed worker's match survived";
  c.StartWorker("rescuer", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 4u);
  int retried = 0;
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["outcome"], "completed") << m.dump();
    retried += m["attempts"].get<int>() == 2 ? 1 : 0;
  }
  EXPECT_EQ(retried, 1);  // exactly the match that was running, once more
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(WorkerE2eTest, ATeamWhoseStderrIsNotUtf8FailsItsMatchAndTheWorkerGoesOn) {
  // Real teams print what their authors' locale writes: a Latin-1 byte, and
  // more than the 2 KB tail of two-byte characters (cut mid-character).
  Cluster c(30);
  std::string e_acute;
  for (int i = 0; i < 1500; ++i) {
    e_acute += "\\303\\251";
  }
  const std::string team = c.dir().Write(
      "bad-team.sh", "#!/bin/sh\nprintf '" + e_acute +
                         "' >&2\nprintf 'caf\\351 \\377\\376 after\\n' >&2\nexit 3\n");
  std::filesystem::permissions(team, std::filesystem::perms::owner_all);
  json reg = json::parse(ReadFile(SourcePath("configs/teams/minisim.json")));
  for (json& t : reg["teams"]) {
    if (t["name"] == "Helios2017") {
      t["argv"] = json::array({team});
    }
  }
  const std::string teams = c.dir().Write("teams.json", reg.dump());
  json spec = json::parse(ReadFile(SourcePath("configs/matchups/demo.json")));
  spec["matchups"] = json::array({spec["matchups"][0]});  // Cyrus2017 against Helios2017
  spec["matchups"][0]["rounds"] = 1;
  spec["matchups"][0]["swap_sides"] = true;
  spec["limits"] = {{"attempts", 1}};
  spec.erase("report");
  const int64_t batch = c.SubmitWith(spec, teams, SourcePath("configs/servers/minisim.json"));
  Subprocess& w = c.StartWorker("utf8", 1);
  ASSERT_TRUE(WaitFor([&] { return c.Show(batch).value("state", "") == "finished"; }, 60s))
      << c.Show(batch).dump();
  const json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 2u);
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m.value("outcome", ""), "team_failed") << m.dump();
    const std::string tail =
        m["provenance"]["stderr_tail"][m["left"] == "Helios2017" ? "left" : "right"];
    ASSERT_GT(tail.size(), 100u);
    // The Latin-1 and stray bytes replaced by U+FFFD, whole characters from the start.
    EXPECT_EQ(tail.substr(tail.size() - 20), "caf\xEF\xBF\xBD \xEF\xBF\xBD\xEF\xBF\xBD after\n");
    EXPECT_EQ(static_cast<unsigned char>(tail[0]), 0xC3) << "the tail starts inside a character";
  }
  EXPECT_FALSE(w.Wait(std::chrono::milliseconds(0)).has_value()) << "the worker died";
  CommandOutput text = RunCommand({BinaryPath("kickoff"), "results", std::to_string(batch),
                                   "--coordinator", c.url(), "--token-file", c.token_file()});
  EXPECT_EQ(text.code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("team_failed"));
}

// A launcher that throws on its first launch, as a fault the worker did not
// foresee would, and launches for real after that.
class ThrowsOnceLauncher : public worker::ProcessLauncher {
 public:
  explicit ThrowsOnceLauncher(worker::ProcessLauncher& real) : real_(real) {}
  Result<std::unique_ptr<worker::Process>> Launch(const worker::ProcessSpec& spec) override {
    if (!thrown_.exchange(true)) {
      throw std::runtime_error("a fault nobody foresaw \xff in the launcher");
    }
    return real_.Launch(spec);
  }

 private:
  worker::ProcessLauncher& real_;
  std::atomic<bool> thrown_{false};
};

TEST(WorkerE2eTest, ATaskWhoseRunThrowsFailsWithTheReasonAndTheWorkerGoesOn) {
  Cluster c(30);
  json spec = json::parse(ReadFile(SourcePath("configs/matchups/demo.json")));
  spec["matchups"] = json::array({spec["matchups"][0]});
  spec["matchups"][0]["rounds"] = 1;
  spec["matchups"][0]["swap_sides"] = true;
  spec["server"]["options"] = {{"server::half_time", 100}};
  spec["limits"] = {{"attempts", 1}};
  spec.erase("report");
  const int64_t batch = c.SubmitWith(spec, SourcePath("configs/teams/minisim.json"),
                                     SourcePath("configs/servers/minisim.json"));
  // The worker in this process, with the launcher that throws, and its
  // logs in parts (the sender thread must not outlive the throw).
  worker::PosixLauncher posix(BinaryPath(""));
  ThrowsOnceLauncher launcher(posix);
  worker::PortAllocator ports(c.port_first(), c.port_first() + 400, c.dir().File("locks"));
  worker::WorkerOptions options;
  options.name = "thrower";
  options.slots = 1;
  options.work_dir = c.dir().File("work");
  options.min_free_bytes = 64 << 20;
  options.part_period = 20ms;
  worker::Worker w(c.endpoint(), options, launcher, ports, nullptr);
  std::thread run([&] { w.Run(); });
  const bool finished =
      WaitFor([&] { return c.Show(batch).value("state", "") == "finished"; }, 60s);
  w.Stop();
  w.Stop();
  run.join();
  ASSERT_TRUE(finished) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 2u);
  int failed = 0, completed = 0;
  for (const json& m : results["matches"]) {
    if (m.value("state", "") == "failed") {
      ++failed;
      EXPECT_EQ(
          m.value("error", ""),
          "the worker failed on this task: a fault nobody foresaw \xEF\xBF\xBD in the launcher");
    } else {
      ++completed;
      EXPECT_EQ(m.value("outcome", ""), "completed") << m.dump();
    }
  }
  EXPECT_EQ(failed, 1) << results.dump();
  EXPECT_EQ(completed, 1) << results.dump();
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(WorkerE2eTest, ATeamThatWritesGarbageAndFailsEveryWayEndsEachMatchInAnOutcome) {
  // tests/support/noisy_team.cc: random bytes, invalid UTF-8 and a 1 MiB
  // line on stdout and stderr, then each way of failing.
  Cluster c(30);
  json reg = json::parse(ReadFile(SourcePath("configs/teams/minisim.json")));
  const std::vector<std::string> modes = {"exit", "segv", "abort", "hang", "flood", "close"};
  json spec = json::parse(ReadFile(SourcePath("configs/matchups/demo.json")));
  spec["matchups"] = json::array();
  for (const std::string& mode : modes) {
    const std::string name =
        "Noisy" + std::string(1, static_cast<char>(std::toupper(mode[0]))) + mode.substr(1);
    reg["teams"].push_back(
        {{"name", name},
         {"team_name", name},
         {"argv", {BinaryPath("noisy-team"), "--fail", mode, "{host}", "{port}"}},
         {"synch_mode", true}});
    spec["matchups"].push_back({{"left", "Helios2017"}, {"right", name}, {"rounds", 1}});
  }
  spec["limits"] = {{"attempts", 1}};
  spec.erase("report");
  const std::string teams = c.dir().Write("teams.json", reg.dump());
  const int64_t batch = c.SubmitWith(spec, teams, SourcePath("configs/servers/minisim.json"));
  Subprocess& w = c.StartWorker("noisy", 2);
  ASSERT_TRUE(WaitFor([&] { return c.Show(batch).value("state", "") == "finished"; }, 150s))
      << c.Show(batch).dump();
  const json results = c.Results(batch);  // parsed: every text in it is valid UTF-8
  ASSERT_EQ(results["matches"].size(), modes.size());
  for (const json& m : results["matches"]) {
    if (m["right"] == "NoisyHang") {
      // It never connects: minisim plays the match without it, recorded
      // invalid with its evidence (rcssserver waits for it: team_failed).
      EXPECT_THAT(m.value("outcome", ""), ::testing::AnyOf("invalid", "team_failed"))
          << m.dump().substr(0, 2000);
      continue;
    }
    EXPECT_EQ(m.value("outcome", ""), "team_failed") << m.dump().substr(0, 2000);
    ASSERT_TRUE(m["provenance"].contains("stderr_tail")) << m["right"];
    const std::string tail = m["provenance"]["stderr_tail"]["right"];
    // The last 2 KB: 2047 x of the long line and its cut character, replaced.
    EXPECT_EQ(tail, std::string(2047, 'x') + "\xEF\xBF\xBD") << m["right"];
  }
  EXPECT_FALSE(w.Wait(std::chrono::milliseconds(0)).has_value()) << "the worker died";
}

TEST(WorkerE2eTest, AProfileWithPinCpusFalseRunsItsMatchesUnboundOnAPinningWorker) {
  if (::sysconf(_SC_NPROCESSORS_ONLN) < 2) {
    GTEST_SKIP() << "one CPU: a 2-slot worker pins nothing anyway";
  }
  Cluster c(30);
  json spec = json::parse(ReadFile(SourcePath("configs/matchups/demo.json")));
  spec["matchups"] = json::array({spec["matchups"][0]});
  spec["matchups"][0]["rounds"] = 1;
  spec["matchups"][0]["swap_sides"] = true;
  spec.erase("report");
  json profile = json::parse(ReadFile(SourcePath("configs/servers/minisim.json")));
  const int64_t pinned = c.SubmitWith(spec, SourcePath("configs/teams/minisim.json"),
                                      c.dir().Write("pinned.json", profile.dump()));
  profile["pin_cpus"] = false;
  const int64_t unbound = c.SubmitWith(spec, SourcePath("configs/teams/minisim.json"),
                                       c.dir().Write("unbound.json", profile.dump()));
  c.StartWorker("pins", 2);
  for (int64_t batch : {pinned, unbound}) {
    ASSERT_TRUE(WaitFor([&] { return c.Show(batch).value("state", "") == "finished"; }, 90s))
        << c.Show(batch).dump();
    for (const json& m : c.Results(batch)["matches"]) {
      EXPECT_EQ(m.value("outcome", ""), "completed") << m.dump();
      // provenance.cpus is there only when the match was bound to its share.
      EXPECT_EQ(m["provenance"].contains("cpus"), batch == pinned) << m["provenance"].dump();
    }
  }
}

// The logs go to kickoffd in parts while the match runs (here parts of 1 KiB,
// looked at every 20 ms); the stored log is whole, and no byte of a part is
// hashed twice by kickoffd.
TEST(WorkerE2eTest, LogsArriveInPartsWhileTheMatchRunsAndAreStoredWhole) {
  Cluster c(30);
  const int64_t batch = c.Submit(1, 500, json::object(), 1);  // 2 matches of 1000 cycles
  c.StartWorker("w1", 2, "", {"--upload-part-kb", "1", "--upload-part-ms", "20"});
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 2u);
  for (const json& m : results["matches"]) {
    ASSERT_EQ(m.value("outcome", ""), "completed") << m.dump();
    const std::string tid = std::to_string(m["task"].get<int64_t>());
    const std::string log = c.dir().File("m" + tid + ".rcg.gz");
    ASSERT_TRUE(c.Download("/v1/tasks/" + tid + "/artifacts/game.rcg.gz", log).ok());
    auto summary = analysis::SummarizeRcg(log);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    EXPECT_TRUE(summary->time_over);
    EXPECT_EQ(summary->left_score, m["left_score"]);
    EXPECT_EQ(summary->right_score, m["right_score"]);
  }
  client::ApiClient api(c.endpoint());
  const std::string metrics = api.Raw("GET", "/metrics")->body;
  auto counter = [&](const std::string& name) {
    const size_t at = metrics.find("\n" + name + " ");
    return at == std::string::npos ? -1 : std::stoll(metrics.substr(at + name.size() + 2));
  };
  EXPECT_GE(counter("kickoff_upload_parts_total"), 4) << metrics;  // both logs of both matches
  EXPECT_GT(counter("kickoff_upload_part_bytes_total"), 0);
  EXPECT_EQ(counter("kickoff_upload_bytes_rehashed_total"), 0);
  EXPECT_EQ(counter("kickoff_uploads_resumed_total"), 0);
}

TEST(WorkerE2eTest, FirstSigtermDrainsSecondCancelsAndReleases) {
  Cluster c(30);
  const int64_t batch = c.Submit(1, 300);  // 4 full-length matches
  Subprocess& w = c.StartWorker("drain", 1);
  ASSERT_TRUE(WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/drain")) >= 3; }, 20s));
  w.Signal(SIGTERM);
  // The running match finishes, then the worker leaves without leasing more.
  auto st = w.Wait(60s);
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0);
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["done"], 1) << show.dump();
  EXPECT_EQ(show["tasks"]["match"]["queued"], 3);

  Subprocess& w2 = c.StartWorker("cancel", 1);
  ASSERT_TRUE(
      WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/cancel")) >= 3; }, 20s));
  w2.Signal(SIGTERM);
  std::this_thread::sleep_for(200ms);
  w2.Signal(SIGTERM);
  st = w2.Wait(30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work/cancel")), 0);
  // The lease went back at once (no waiting for it to expire) without spending an attempt.
  show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["leased"], 0) << show.dump();
  EXPECT_EQ(show["tasks"]["match"]["queued"], 3);
  const json results = c.Results(batch);
  for (const json& m : results["matches"]) {
    if (m["state"] == "queued") {
      EXPECT_EQ(m["attempts"], 0) << m.dump();
    }
  }
}

TEST(WorkerE2eTest, ReleaseOnTermGivesTheLeaseBackWhenTheMatchGetsTheSameSignal) {
  // As under Slurm's scancel: SIGTERM reaches the worker and every process
  // of its match at once.
  Cluster c(60);
  const int64_t batch = c.Submit(1, 300, json::object(), 1);  // 2 full-length matches
  Subprocess& w = c.StartWorker("slurmish", 1, "", {"--release-on-term"});
  const std::string dir = c.dir().File("work/slurmish");
  ASSERT_TRUE(WaitFor([&] { return Cluster::MatchProcessesUnder(dir) >= 3; }, 20s));
  std::this_thread::sleep_for(500ms);  // kicked off
  for (pid_t p : Cluster::MatchPidsUnder(dir)) {
    ::kill(p, SIGTERM);
  }
  w.Signal(SIGTERM);
  auto st = w.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_EQ(Cluster::MatchProcessesUnder(dir), 0);
  // Given back at once (the lease has 60 s), no attempt spent, no failure recorded.
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["leased"], 0) << show.dump();
  EXPECT_EQ(show["tasks"]["match"]["queued"], 2) << show.dump();
  for (const json& m : c.Results(batch)["matches"]) {
    EXPECT_EQ(m["attempts"], 0) << m.dump();
  }
  EXPECT_THAT(ReadFile(c.dir().File("slurmish.err")) + ReadFile(c.dir().File("slurmish.out")),
              HasSubstr("lease given back"));
}

TEST(WorkerE2eTest, AWorkerShortOfDiskLeasesNothingUntilThereIsRoom) {
  Cluster c(30);
  const int64_t batch = c.Submit(1, 50, json::object(), 1);  // 2 short matches
  // More free space than any disk has: it must not take a task.
  Subprocess& w = c.StartWorker("full", 1, "", {"--min-free-mb", "1000000000"});
  auto log = [&] {
    return ReadFile(c.dir().File("full.out")) + ReadFile(c.dir().File("full.err"));
  };
  ASSERT_TRUE(WaitFor([&] { return log().find("leasing nothing") != std::string::npos; }, 10s))
      << log();
  EXPECT_THAT(log(), HasSubstr("--min-free-mb"));
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(c.Show(batch)["tasks"]["match"]["queued"], 2);
  w.Signal(SIGTERM);
  ASSERT_TRUE(w.Wait(10s).has_value());
  c.StartWorker("roomy", 1);
  ASSERT_TRUE(c.WaitFinished(batch, 60s)) << c.Show(batch).dump();
}

}  // namespace
}  // namespace kickoff::testing
