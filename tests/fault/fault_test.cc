// The fault suite: real kickoffd and kickoff-worker processes on loopback,
// minisim matches, and the faults a week of cluster time brings: a daemon
// killed mid-batch, a worker killed mid-upload, a full disk, broken uploads
// and late completions, and a crowd of clients at once. Each test counts what
// it injected; nothing may be lost, duplicated or left running.
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "client/api_client.h"
#include "core/artifact_root.h"
#include "core/sha256.h"
#include "tests/support/cluster.h"
#include "tests/support/tcp_proxy.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

// Every artifact of every match downloads with the size and sha256 recorded for it.
void ExpectArtifactsIntact(Cluster& c, const json& results) {
  int checked = 0;
  for (const json& m : results["matches"]) {
    for (const json& a : m["artifacts"]) {
      const std::string path = c.dir().File("back-" + std::to_string(m["task"].get<int64_t>()) +
                                            "-" + a["name"].get<std::string>());
      Status s = c.Download("/v1/tasks/" + std::to_string(m["task"].get<int64_t>()) +
                                "/artifacts/" + a["name"].get<std::string>(),
                            path);
      ASSERT_TRUE(s.ok()) << s.ToString();
      auto d = Sha256File(path);
      ASSERT_TRUE(d.ok());
      EXPECT_EQ(d->sha256, a["sha256"]) << m.dump();
      EXPECT_EQ(d->size, a["size"].get<int64_t>());
      fs::remove(path);
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

// Matches played a second time.
int PlayedTwice(const json& results) {
  int n = 0;
  for (const json& m : results["matches"]) {
    n += m["attempts"].get<int>() == 2 ? 1 : 0;
  }
  return n;
}

// Files left in the upload staging area ("*.part": an upload cut off).
int PartialUploads(Cluster& c) {
  int n = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(c.dir().File("data/artifacts/staging"), ec);
       it != fs::recursive_directory_iterator(); ++it) {
    n += it->path().extension() == ".part" ? 1 : 0;
  }
  return n;
}

// With a shared root: every match's logs are there under the attempt that
// completed it (and only that one), none went through kickoffd's data
// directory, nothing is half-written.
void ExpectEachLogOnceInTheRoot(Cluster& c, int64_t batch, const json& results,
                                const std::string& root) {
  const SharedRootFiles in_root = SharedRootContents(root);
  EXPECT_EQ(in_root.parts, 0);
  EXPECT_EQ(in_root.attempts.size(), results["matches"].size());
  for (const json& m : results["matches"]) {
    const int64_t task = m["task"].get<int64_t>();
    EXPECT_FALSE(fs::exists(c.dir().File("data/artifacts/" + std::to_string(task))));
    const std::string key = "b" + std::to_string(batch) + "/t" + std::to_string(task);
    auto it = in_root.attempts.find(key);
    ASSERT_NE(it, in_root.attempts.end()) << key;
    EXPECT_EQ(it->second.size(), 1u) << key << ": an attempt that did not complete kept files";
  }
}

// 40 short matches on a 2-slot worker; kickoffd SIGKILLed three times at
// random moments and restarted on the same data and port.
void KillKickoffdThreeTimes(const std::string& root) {
  const std::vector<std::string> shared =
      root.empty() ? std::vector<std::string>{} : std::vector<std::string>{"--artifact-root", root};
  Cluster c(3, {}, "127.0.0.1", shared);
  const int64_t batch = c.Submit(10, 50);  // 40 short matches
  c.StartWorker("w1", 2, "", shared);
  const unsigned seed = static_cast<unsigned>(std::random_device{}());
  std::mt19937 rng(seed);
  std::cout << "fault: kill points drawn with seed " << seed << std::endl;
  std::uniform_int_distribution<int> before_ms(300, 2500), down_ms(50, 1000);
  int kills = 0;
  for (int i = 0; i < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(before_ms(rng)));
    const json shown = c.Show(batch);
    std::cout << "fault: SIGKILL of kickoffd " << i + 1 << " with " << shown["matches"].dump()
              << std::endl;
    c.KillDaemon();
    ++kills;
    std::this_thread::sleep_for(std::chrono::milliseconds(down_ms(rng)));
    c.RestartDaemon();
  }
  ASSERT_TRUE(c.WaitFinished(batch, 180s)) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ExpectOneCompletedResultPerMatch(results, 40);
  ExpectArtifactsIntact(c, results);
  if (!root.empty()) {
    ExpectEachLogOnceInTheRoot(c, batch, results, root);
  }
  EXPECT_EQ(kills, 3);
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(FaultTest, KickoffdKilledThreeTimesMidBatchLosesNothing) { KillKickoffdThreeTimes(""); }

TEST(FaultTest, KickoffdKilledThreeTimesMidBatchWithASharedRootLosesNothingAndKeepsNothingTwice) {
  TempDir shared;
  KillKickoffdThreeTimes(shared.File("root"));
}

TEST(FaultTest, AWorkerKilledBeforeItsCompletionLeavesNoFilesOfThatAttemptInTheSharedRoot) {
  TempDir shared;
  const std::string root = shared.File("root");
  Cluster c(2, {}, "127.0.0.1", {"--artifact-root", root});
  TcpProxy proxy(client::Endpoint::Parse(c.url().substr(7))->port);
  // The victim's first completion stops after 10 bytes: its logs are written
  // and fsynced in the root, and kickoffd never hears of them.
  proxy.HoldAfter("/complete", 10, 1);
  const int64_t batch = c.Submit(1, 100, json::object(), 1);  // 2 matches
  Subprocess& victim = c.StartWorker(
      "victim", 1, "http://127.0.0.1:" + std::to_string(proxy.port()), {"--artifact-root", root});
  ASSERT_TRUE(WaitFor([&] { return proxy.held() >= 1; }, 60s))
      << "the victim never completed a match";
  EXPECT_EQ(SharedRootContents(root).attempts.size(), 1u);  // the held attempt's files are there
  victim.Signal(SIGKILL);
  ASSERT_TRUE(victim.Wait(5s).has_value());
  // The lease expires (2 s) and the attempt's directory goes with it.
  EXPECT_TRUE(WaitFor([&] { return SharedRootContents(root).attempts.empty(); }, 15s))
      << "the dead attempt's files outlived its lease";
  c.StartWorker("rescuer", 2, "", {"--artifact-root", root});
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ExpectOneCompletedResultPerMatch(results, 2);
  EXPECT_EQ(PlayedTwice(results), 1);  // the match whose completion was cut, once more
  ExpectArtifactsIntact(c, results);
  ExpectEachLogOnceInTheRoot(c, batch, results, root);
}

TEST(FaultTest, WorkerKilledMidUploadLeavesNothingHalfStored) {
  Cluster c(2);
  TcpProxy proxy(client::Endpoint::Parse(c.url().substr(7))->port);
  // The victim's upload of its first game log stops after 100 kB.
  proxy.HoldAfter("/artifacts/game.rcg.gz", 100000);
  const int64_t batch = c.Submit(1, 300, json::object(), 1);  // 2 matches
  // Logs go whole, after the match: a part of the other log, staged while
  // the match ran, would be a second part file.
  Subprocess& victim = c.StartWorker(
      "victim", 1, "http://127.0.0.1:" + std::to_string(proxy.port()), {"--upload-part-kb", "0"});
  ASSERT_TRUE(WaitFor([&] { return proxy.held() >= 1; }, 60s))
      << "the victim never uploaded a game log";
  ASSERT_TRUE(WaitFor([&] { return PartialUploads(c) == 1; }, 5s))
      << "no half-written upload to cut";
  victim.Signal(SIGKILL);
  ASSERT_TRUE(victim.Wait(5s).has_value());
  // kickoffd sees the upload end halfway; the part stays under the dead
  // attempt, for a resumption, while its lease lasts, and goes when the
  // lease expires.
  EXPECT_EQ(PartialUploads(c), 1);
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work/victim")), 0);
  EXPECT_TRUE(WaitFor([&] { return PartialUploads(c) == 0; }, 15s))
      << "the dead attempt's part outlived its lease";
  c.StartWorker("rescuer", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ExpectOneCompletedResultPerMatch(results, 2);
  EXPECT_EQ(PlayedTwice(results), 1);  // the match whose upload was cut, once more
  ExpectArtifactsIntact(c, results);
  EXPECT_EQ(PartialUploads(c), 0);
}

TEST(FaultTest, AnUploadWhoseConnectionGoesSilentIsResumedOnANewOne) {
  Cluster c(30);
  TcpProxy proxy(client::Endpoint::Parse(c.url().substr(7))->port);
  // The first upload of a game log stops after 100 kB: the connection stays
  // open and silent, as over a link that went down.
  proxy.HoldAfter("/artifacts/game.rcg.gz", 100000, 1);
  const int64_t batch = c.Submit(1, 300, json::object(), 1);  // 2 matches
  // The logs go whole, after the match (parts, and a part cut off, are
  // KickoffdUploadTest's).
  c.StartWorker("w1", 2, "http://127.0.0.1:" + std::to_string(proxy.port()),
                {"--http-timeout", "2", "--upload-part-kb", "0"});
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  EXPECT_EQ(proxy.held(), 1);
  const json results = c.Results(batch);
  ExpectOneCompletedResultPerMatch(results, 2);
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["attempts"], 1) << m.dump();  // no match played twice
  }
  ExpectArtifactsIntact(c, results);
  // The worker gave up on the silent connection, asked what had arrived and
  // sent only the rest.
  const std::string log = ReadFile(c.dir().File("w1.err")) + ReadFile(c.dir().File("w1.out"));
  EXPECT_THAT(log, HasSubstr("resuming the upload of game.rcg.gz at byte"));
  const std::string metrics = c.Api().Raw("GET", "/metrics")->body;
  EXPECT_THAT(metrics, HasSubstr("kickoff_uploads_resumed_total 1\n"));
  EXPECT_EQ(PartialUploads(c), 0);
}

TEST(FaultTest, ATaskThatComesBackWhileItsOldAttemptWindsDownRunsAgain) {
  // A 3 s lease, an upload held for the worker's 8 s timeout, and the link
  // down for 5 s meanwhile: the lease expires under the upload, and the same
  // worker, with a slot free, leases the task again while the old attempt is
  // still waiting on its upload.
  Cluster c(3);
  TcpProxy proxy(client::Endpoint::Parse(c.url().substr(7))->port);
  proxy.HoldAfter("/artifacts/game.rcg.gz", 100000, 1);
  const int64_t batch = c.Submit(1, 50, json::object(), 1);  // 2 short matches
  Subprocess& w = c.StartWorker("w1", 2, "http://127.0.0.1:" + std::to_string(proxy.port()),
                                {"--http-timeout", "8"});
  ASSERT_TRUE(WaitFor([&] { return proxy.held() == 1; }, 60s));
  proxy.Pause();
  std::this_thread::sleep_for(5s);
  proxy.Resume();
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ExpectOneCompletedResultPerMatch(results, 2);
  int again = 0;
  for (const json& m : results["matches"]) {
    again += m["attempts"] == 2 ? 1 : 0;
  }
  EXPECT_GE(again, 1) << results.dump();  // the held one; the other's lease may have gone too
  const std::string log = ReadFile(c.dir().File("w1.out")) + ReadFile(c.dir().File("w1.err"));
  EXPECT_THAT(log, HasSubstr("is no longer ours"));
  // The old attempt ends quietly: no completion from it, and the worker lives on.
  std::this_thread::sleep_for(4s);  // past the old attempt's 8 s upload timeout
  EXPECT_TRUE(w.Running()) << log;
  ExpectArtifactsIntact(c, results);
}

TEST(FaultTest, FullDiskFailsTheUploadWithAReasonAndKickoffdKeepsServing) {
  // kickoffd may write files of at most 2 MB: its database fits, a full
  // match's game log (about 3.6 MB compressed) does not.
  Cluster c(3, {"/usr/bin/prlimit", "--fsize=2000000", "--"});
  const int64_t batch = c.Submit(1, 300, json{{"limits", {{"attempts", 2}}}}, 1);  // 2 full matches
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 2u);
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["state"], "failed") << m.dump();
    EXPECT_EQ(m["attempts"], 2) << m.dump();  // the budget, then failed
    EXPECT_THAT(m.value("error", ""), HasSubstr("cannot store the upload: File too large"))
        << m.dump();
    EXPECT_TRUE(m["artifacts"].empty());
  }
  EXPECT_EQ(PartialUploads(c), 0);
  // Still serving: health, a new batch, its status.
  EXPECT_TRUE(c.daemon().Running());
  EXPECT_TRUE(c.Get("/v1/health").value("ok", false));
  const int64_t next = c.Submit(1, 50, json::object(), 1);
  EXPECT_EQ(c.Show(next).value("state", ""), "running");
}

// A raw HTTP/1.1 exchange on a fresh connection: the status line's code.
int RawExchange(int port, const std::string& bytes, bool close_early) {
  const int fd = ConnectLoopback(port);
  if (fd < 0) {
    return -1;
  }
  (void)!::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
  if (close_early) {
    ::close(fd);
    return 0;
  }
  char buf[512] = {};
  ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
  ::close(fd);
  return n > 12 ? std::atoi(buf + 9) : -1;
}

// A counter of kickoffd's /metrics (-1 when it is not there).
int64_t Counter(Cluster& c, const std::string& name) {
  auto m = c.Api().Raw("GET", "/metrics");
  const std::string key = "\n" + name + " ";
  const size_t at = m.ok() ? m->body.find(key) : std::string::npos;
  return at == std::string::npos ? -1 : std::stoll(m->body.substr(at + key.size()));
}

// What kickoffd holds of an attempt's upload of game.rcg.gz (-1: unknown).
int64_t Received(client::ApiClient& api, const std::string& tid, const std::string& attempt) {
  auto up = api.Call(
      "GET", "/v1/tasks/" + tid + "/uploads/game.rcg.gz?attempt_id=" + client::UrlEncode(attempt));
  return up.ok() ? (*up)["received"].get<int64_t>() : -1;
}

// Whether a lease reply gives task tid as its attempt n.
bool LeasedAs(const json& lease, const std::string& tid, int n) {
  return std::any_of(lease["tasks"].begin(), lease["tasks"].end(), [&](const json& t) {
    return std::to_string(t["id"].get<int64_t>()) == tid && t["attempt"] == n;
  });
}

// Each test below counts a fault as injected once kickoffd shows that it
// met it (what it holds, its answer, its counters), not when the test sent it.
TEST(FaultTest, TruncatedCorruptedLateAndDuplicateDeliveriesAreRefused) {
  Cluster c(2);
  const int64_t batch = c.Submit(1, 50, json::object(), 1);
  client::ApiClient api = c.Api();
  auto lease =
      api.Call("POST", "/v1/lease", json{{"worker", "fake"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok());
  const json task = (*lease)["tasks"][0];
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  const std::string attempt = task["attempt_id"];
  const int port = client::Endpoint::Parse(c.url().substr(7))->port;
  std::string token;
  std::ifstream(c.dir().File("data/token")) >> token;
  const std::string content(200000, 'k');
  const std::string target =
      "/v1/tasks/" + tid + "/artifacts/game.rcg.gz?attempt_id=" + client::UrlEncode(attempt) +
      "&size=" + std::to_string(content.size()) + "&sha256=" + Sha256Hex(content);
  const std::string head = "PUT " + target + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                           token + "\r\nContent-Length: " + std::to_string(content.size()) +
                           "\r\n\r\n";
  int injected = 0;
  // Truncated: half the body, then the connection closes. The half stays as
  // a part, for a resumption; it is no artifact.
  RawExchange(port, head + content.substr(0, content.size() / 2), true);
  EXPECT_TRUE(WaitFor([&] { return PartialUploads(c) == 1; }, 5s));
  injected += Received(api, tid, attempt) == static_cast<int64_t>(content.size() / 2);
  // Corrupted: the right length, one byte changed. It starts over (no
  // offset), and what does not match is removed, the old half with it.
  std::string corrupt = content;
  corrupt[1000] = 'X';
  const int corrupt_status = RawExchange(port, head + corrupt, false);
  EXPECT_EQ(corrupt_status, 400);
  EXPECT_EQ(PartialUploads(c), 0);
  injected += corrupt_status == 400 && Received(api, tid, attempt) == 0;
  // Neither left an artifact to complete with.
  json done = {{"attempt_id", attempt},
               {"success", true},
               {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}},
               {"artifacts", {"game.rcg.gz"}}};
  EXPECT_FALSE(api.Call("POST", "/v1/tasks/" + tid + "/complete", done).ok());
  // A completion after the lease expired (2 s, no heartbeat): refused.
  std::this_thread::sleep_for(3500ms);
  done["artifacts"] = json::array();
  auto late = api.Call("POST", "/v1/tasks/" + tid + "/complete", done);
  EXPECT_EQ(late.status().code(), StatusCode::kFailedPrecondition) << late.status().ToString();
  json rows = c.Results(batch)["matches"];
  for (const json& m : rows) {
    EXPECT_FALSE(m.contains("outcome")) << m.dump();
    EXPECT_TRUE(m["artifacts"].empty());
  }
  // The next attempt completes once; sent again, it gets the same answer.
  lease =
      api.Call("POST", "/v1/lease", json{{"worker", "fake"}, {"kinds", {"match"}}, {"slots", 2}});
  ASSERT_TRUE(lease.ok());
  ASSERT_FALSE((*lease)["tasks"].empty());
  const json again = (*lease)["tasks"][0];
  // Expired: kickoffd refused it, and leases the task again as attempt 2.
  injected += late.status().code() == StatusCode::kFailedPrecondition && LeasedAs(*lease, tid, 2);
  json ok = done;
  ok["attempt_id"] = again["attempt_id"];
  const std::string again_id = std::to_string(again["id"].get<int64_t>());
  auto first = api.Call("POST", "/v1/tasks/" + again_id + "/complete", ok);
  auto twice = api.Call("POST", "/v1/tasks/" + again_id + "/complete", ok);  // no answer seen
  ASSERT_TRUE(first.ok() && twice.ok()) << twice.status().ToString();
  EXPECT_EQ(*twice, *first);  // the same answer, reported once:
  injected +=
      *twice == *first && Counter(c, "kickoff_matches_reported_total{outcome=\"completed\"}") == 1;
  int with_outcome = 0;
  const json results = c.Results(batch);
  for (const json& m : results["matches"]) {
    with_outcome += m.contains("outcome") ? 1 : 0;
  }
  EXPECT_EQ(with_outcome, 1) << results.dump();
  EXPECT_EQ(PartialUploads(c), 0);
  EXPECT_EQ(injected, 4);
}

// Writes `bytes` as the task's game.rcg.gz at its attempt's place in the
// shared root (as game.rcg.gz.part with part), as a worker would; the
// completion that names it, declaring `declared`.
json WriteIntoRoot(const std::string& root, int64_t batch, const json& task,
                   const std::string& bytes, const std::string& declared, bool part) {
  const std::string rel = artifact_root::PathOf(
      batch, task["id"].get<int64_t>(), task["attempt_id"].get<std::string>(), "game.rcg.gz");
  fs::create_directories(fs::path(root + "/" + rel).parent_path());
  std::ofstream(root + "/" + rel + (part ? ".part" : ""), std::ios::binary) << bytes;
  return json{{"attempt_id", task["attempt_id"]},
              {"success", true},
              {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}},
              {"shared_artifacts",
               {{{"name", "game.rcg.gz"},
                 {"path", rel},
                 {"size", declared.size()},
                 {"sha256", Sha256Hex(declared)}}}}};
}

TEST(FaultTest, SharedArtifactsTruncatedHalfWrittenCorruptedLateOrTwiceAreRefusedOrCaught) {
  TempDir shared;
  const std::string root = shared.File("root");
  Cluster c(2, {}, "127.0.0.1", {"--artifact-root", root});
  const int64_t batch = c.Submit(1, 50, json::object(), 1);  // 2 matches
  client::ApiClient api = c.Api();
  auto lease =
      api.Call("POST", "/v1/lease", json{{"worker", "fake"}, {"kinds", {"match"}}, {"slots", 2}});
  ASSERT_TRUE(lease.ok());
  ASSERT_EQ((*lease)["tasks"].size(), 2u);
  const std::string content(200000, 'k');
  auto write = [&](const json& task, const std::string& bytes, bool part = false) {
    return WriteIntoRoot(root, batch, task, bytes, content, part);
  };
  auto complete = [&](const json& task, const json& body) {
    return api.Call("POST", "/v1/tasks/" + std::to_string(task["id"].get<int64_t>()) + "/complete",
                    body);
  };
  const json a = (*lease)["tasks"][0], b = (*lease)["tasks"][1];
  int injected = 0;
  // Corrupted after it was written: the right size, one byte changed. The
  // size check takes it; kickoffd's verifier finds it, and it is never served.
  std::string corrupt = content;
  corrupt[1000] = 'X';
  ASSERT_TRUE(complete(b, write(b, corrupt)).ok());
  // Truncated: half the bytes in place. Refused by size; nothing recorded.
  auto r = complete(a, write(a, content.substr(0, content.size() / 2)));
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("/shared_artifacts/0/size"));
  auto recorded = [&] { return Counter(c, "kickoff_shared_artifacts_recorded_total"); };
  injected += r.status().code() == StatusCode::kInvalidArgument && recorded() == 1;  // b's only
  // Half-written: only NAME.part (a worker that died while copying).
  fs::remove_all(
      root + "/" +
      artifact_root::AttemptDir(batch, a["id"].get<int64_t>(), a["attempt_id"].get<std::string>()));
  r = complete(a, write(a, content, true));
  EXPECT_THAT(r.status().message(),
              HasSubstr("game.rcg.gz: no such file or directory in kickoffd's artifact root"));
  injected += r.status().code() == StatusCode::kInvalidArgument && recorded() == 1;
  // Late: a's lease expires (2 s, no heartbeat); its directory goes, and
  // the completion that comes after is refused.
  const json late_body = write(a, content);
  const std::string late_dir =
      root + "/" +
      artifact_root::AttemptDir(batch, a["id"].get<int64_t>(), a["attempt_id"].get<std::string>());
  EXPECT_TRUE(WaitFor([&] { return !fs::exists(late_dir); }, 10s));
  const StatusCode late = complete(a, late_body).status().code();
  EXPECT_EQ(late, StatusCode::kFailedPrecondition);
  injected += late == StatusCode::kFailedPrecondition &&
              Counter(c, "kickoff_shared_attempts_dropped_total") == 1;
  const std::string info_b =
      "/v1/tasks/" + std::to_string(b["id"].get<int64_t>()) + "/artifacts/game.rcg.gz";
  EXPECT_TRUE(
      WaitFor([&] { return c.Get(info_b + "?info=1").value("verified", "") == "mismatch"; }, 10s));
  Status served = c.Download(info_b, c.dir().File("corrupt.gz"));
  EXPECT_EQ(served.code(), StatusCode::kFailedPrecondition) << served.ToString();
  EXPECT_THAT(served.message(), HasSubstr("no longer has its recorded sha256"));
  injected += Counter(c, "kickoff_shared_artifacts_verified_total{result=\"mismatch\"}") == 1;
  // The next attempt completes once; sent again, it gets the same answer.
  lease =
      api.Call("POST", "/v1/lease", json{{"worker", "fake"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok());
  ASSERT_EQ((*lease)["tasks"].size(), 1u);
  const json again = (*lease)["tasks"][0];
  ASSERT_EQ(again["id"], a["id"]);
  const json ok = write(again, content);
  auto first = complete(again, ok), twice = complete(again, ok);  // the same answer, once
  ASSERT_TRUE(first.ok() && twice.ok()) << twice.status().ToString();
  injected += *twice == *first && recorded() == 2;
  const json results = c.Results(batch);
  ExpectOneCompletedResultPerMatch(results, 2);
  const SharedRootFiles in_root = SharedRootContents(root);
  EXPECT_EQ(in_root.parts, 0);
  EXPECT_EQ(in_root.attempts.size(), 2u);  // one attempt of each task
  for (const auto& [task, attempts] : in_root.attempts) {
    EXPECT_EQ(attempts.size(), 1u) << task;
  }
  EXPECT_EQ(injected, 5);
}

int OpenDescriptors(pid_t pid) {
  int n = 0;
  std::error_code ec;
  for (auto it = fs::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec);
       it != fs::directory_iterator(); ++it) {
    ++n;
  }
  return n;
}

// kickoffd's descriptors after a results read: it runs on a reader thread
// with a read-only connection of its own, and SQLite keeps that
// connection's descriptor of kickoff.db open after it closes while
// kickoffd's own connection holds a lock on the file (a POSIX lock would go
// with it), for the next read to take again. One such descriptor per reader
// thread at most; not a leak.
int SettledDescriptors(Cluster& c, int64_t batch) {
  EXPECT_TRUE(c.Results(batch).contains("matches"));
  return OpenDescriptors(c.daemon().pid());
}

TEST(FaultTest, TwoHundredClientsForThirtySecondsAreAllAnswered) {
  Cluster c(30);
  // 5,000 tasks to lease: they run out within the 30 s, and leasing from an
  // empty queue is part of the mix.
  const int64_t batch = c.Submit(625, 50, json::object(), 4);
  const std::string status = "/v1/batches/" + std::to_string(batch);
  const pid_t daemon = c.daemon().pid();
  const int baseline = SettledDescriptors(c, batch);
  std::atomic<int64_t> answered{0}, completed{0}, transport_errors{0}, unexpected{0};
  std::mutex mu;
  std::map<int, int64_t> by_code;
  // 30 s; KICKOFF_LOAD_SECONDS shortens it for a quick local run.
  const char* env_seconds = std::getenv("KICKOFF_LOAD_SECONDS");
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::seconds(env_seconds ? std::atoi(env_seconds) : 30);
  std::vector<std::thread> clients;
  for (int i = 0; i < 200; ++i) {
    clients.emplace_back([&, i] {
      client::ApiClient api = c.Api();
      std::map<int, int64_t> mine;
      auto count = [&](const Result<json>& r) {
        ++answered;
        if (r.ok()) {
          ++mine[200];
        } else if (r.status().code() == StatusCode::kUnavailable) {
          ++transport_errors;
        } else {
          ++unexpected;
          ++mine[static_cast<int>(r.status().code())];
        }
      };
      for (int round = 0; std::chrono::steady_clock::now() < until; ++round) {
        count(api.Call("GET", status));
        auto lease = api.Call(
            "POST", "/v1/lease",
            json{{"worker", "load-" + std::to_string(i)}, {"kinds", {"match"}}, {"slots", 1}});
        count(lease);
        if (lease.ok() && !(*lease)["tasks"].empty()) {
          const json& t = (*lease)["tasks"][0];
          json body = {{"attempt_id", t["attempt_id"]},
                       {"success", true},
                       {"result",
                        {{"outcome", "completed"}, {"left_score", round % 3}, {"right_score", 1}}}};
          auto done = api.Call(
              "POST", "/v1/tasks/" + std::to_string(t["id"].get<int64_t>()) + "/complete", body);
          count(done);
          completed += done.ok() ? 1 : 0;
        }
      }
      std::lock_guard<std::mutex> lock(mu);
      for (auto [code, n] : mine) {
        by_code[code] += n;
      }
    });
  }
  for (auto& t : clients) {
    t.join();
  }
  std::cout << "fault: load: " << answered << " requests answered, " << completed << " completions"
            << std::endl;
  EXPECT_EQ(transport_errors, 0);
  EXPECT_EQ(unexpected, 0) << json(by_code).dump();
  EXPECT_GT(completed, 200);
  // Every completion stored once.
  int64_t stored = 0;
  const json results = c.Results(batch);
  ASSERT_TRUE(results.contains("matches")) << results.dump();
  for (const json& m : results["matches"]) {
    stored += m.contains("outcome") ? 1 : 0;
  }
  EXPECT_EQ(stored, completed.load());
  // The connections are gone, and so are their descriptors.
  EXPECT_TRUE(WaitFor([&] { return OpenDescriptors(daemon) <= baseline; }, 10s))
      << OpenDescriptors(daemon) << " descriptors open, " << baseline << " before the load";
  EXPECT_TRUE(c.daemon().Running());
}

}  // namespace
}  // namespace kickoff::testing
