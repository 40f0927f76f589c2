// The worker's loop and delivery against FakeCoordinator: leasing, running
// an extract task in the process, uploads, completions and their retries, a
// refused token, an unreadable task. No sockets, no database; the real
// kickoffd runs in tests/integration/worker_e2e_test.cc. The worker waits on
// a FastClock (25 times the real one): its backoffs, polls and heartbeats
// take a 25th of their time.
#include "worker/worker_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/artifact_root.h"
#include "core/sha256.h"
#include "tests/support/fake_coordinator.h"
#include "tests/support/fake_launcher.h"
#include "tests/support/fast_clock.h"
#include "tests/support/temp_dir.h"
#include "worker/delivery.h"

namespace kickoff::worker {
namespace {

using kickoff::testing::FakeCoordinator;
using kickoff::testing::TempDir;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

std::string Fixture(const std::string& name) {
  std::ifstream in(std::string(KICKOFF_SOURCE_DIR) + "/tests/fixtures/rcg/" + name,
                   std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An extract task of the small version-5 log, stored as task 1's game log.
msg::LeasedTask ExtractTask(int64_t id) {
  msg::ExtractPayload p;
  p.match_task = 1;
  p.artifact = "game.rcg.gz";
  p.log_id = "match-1";
  p.left = "Cyrus";
  p.right = "Helios";
  p.teams = {"Cyrus"};
  p.log_names = {{"Cyrus", "CYRUS"}};
  p.levels = {FeatureLevel::kLow, FeatureLevel::kHigh};
  msg::LeasedTask t;
  t.id = id;
  t.batch = 1;
  t.kind = TaskKind::kExtract;
  t.attempt = 1;
  t.attempt_id = "attempt-" + std::to_string(id);
  t.payload = p.ToJson();
  return t;
}

class WorkerLoopTest : public ::testing::Test {
 protected:
  WorkerLoopTest() : launcher_(clock_), ports_(40000, 40030, dir_.File("locks")) {
    fake_.Store(1, "game.rcg.gz", Fixture("v5_small.rcg"));
  }

  WorkerOptions Options() {
    WorkerOptions options;
    options.name = "w1";
    options.work_dir = dir_.File("work");
    options.poll = 10ms;
    options.min_free_bytes = 0;
    options.retry_for = 300s;  // 12 s of real time
    options.artifact_root = artifact_root_;
    options.clock = &fast_clock_;
    return options;
  }
  // Puts task 1's game log into a shared artifact root instead (with the
  // sha256 kickoffd would have recorded, or `recorded`), and gives the
  // worker that root.
  std::string ShareTheLog(const std::string& recorded = "") {
    artifact_root_ = dir_.File("shared");
    const std::string rel = "b1/t1/attempt-1/game.rcg.gz";
    std::filesystem::create_directories(artifact_root_ + "/b1/t1/attempt-1");
    const std::string bytes = Fixture("v5_small.rcg");
    std::ofstream(artifact_root_ + "/" + rel, std::ios::binary) << bytes;
    fake_.StoreShared(1, {"game.rcg.gz", static_cast<int64_t>(bytes.size()),
                          recorded.empty() ? Sha256Hex(bytes) : recorded, "shared", rel, "digest"});
    return artifact_root_ + "/" + rel;
  }

  // Runs a worker until pred holds or 10 s pass,
  // then stops it; Run()'s exit code.
  int RunUntil(const std::function<bool()>& pred) {
    Worker worker(fake_.Factory(), Options(), launcher_, ports_, nullptr);
    int code = -1;
    std::thread run([&] { code = worker.Run(); });
    reached_ = fake_.WaitUntil(pred, 10s);
    worker.Stop();
    run.join();
    return code;
  }

  // Runs a worker with two extract tasks held at their download (so that
  // they run for a while) until pred holds, then lets them go, and stops it
  // once a completion is in.
  void RunHeld(const std::function<bool()>& pred) {
    fake_.SetLeaseMs(800);  // a heartbeat every 200 ms
    fake_.HoldDownloads(true);
    fake_.Queue(ExtractTask(5));
    fake_.Queue(ExtractTask(6));
    WorkerOptions options = Options();
    options.slots = 2;
    Worker worker(fake_.Factory(), options, launcher_, ports_, nullptr);
    int code = -1;
    std::thread run([&] { code = worker.Run(); });
    reached_ = fake_.WaitUntil(pred, 10s);
    EXPECT_TRUE(reached_);
    fake_.HoldDownloads(false);
    fake_.WaitUntil([&] { return !fake_.Completions().empty(); }, 10s);
    worker.Stop();
    run.join();
    EXPECT_EQ(code, 0);
  }

  TempDir dir_;
  std::string artifact_root_;
  FakeCoordinator fake_;
  kickoff::testing::FakeClock clock_;
  kickoff::testing::FastClock fast_clock_{25};
  kickoff::testing::FakeLauncher launcher_;
  PortAllocator ports_;
  bool reached_ = false;
};

TEST_F(WorkerLoopTest, AnExtractTaskIsRunAndCompletedWithItsShardsUploaded) {
  fake_.Queue(ExtractTask(5));
  EXPECT_EQ(RunUntil([&] { return fake_.Calls("complete") > 0; }), 0);
  ASSERT_TRUE(reached_);
  const auto done = fake_.Completions();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].first, 5);
  const msg::Completion& c = done[0].second;
  EXPECT_TRUE(c.success) << c.error;
  EXPECT_EQ(c.attempt_id, "attempt-5");
  ASSERT_EQ(c.artifacts.size(), 2u);  // one shard per level
  const auto uploads = fake_.Uploads();
  for (const std::string& name : c.artifacts) {
    auto it = uploads.find({5, name});
    ASSERT_NE(it, uploads.end()) << name;
    EXPECT_TRUE(it->second.complete);
    EXPECT_EQ(it->second.sha256.size(), 64u);
    EXPECT_EQ(it->second.bytes.substr(0, 2), "\x1f\x8b");  // a gzip shard, whole
  }
  ASSERT_TRUE(c.result.has_value());
  EXPECT_EQ((*c.result)["log"]["id"], "match-1");
}

TEST_F(WorkerLoopTest, ATaskWhosePayloadCannotBeReadFailsSayingWhere) {
  msg::LeasedTask t = ExtractTask(6);
  t.payload.erase("log_id");
  fake_.Queue(t);
  RunUntil([&] { return fake_.Calls("complete") > 0; });
  const auto done = fake_.Completions();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_FALSE(done[0].second.success);
  EXPECT_THAT(done[0].second.error, HasSubstr("bad task payload: payload"));
  EXPECT_THAT(done[0].second.error, HasSubstr("log_id"));
}

TEST_F(WorkerLoopTest, ACompletionIsSentAgainUntilTheCoordinatorIsBackAndArrivesOnce) {
  fake_.FailNext("complete", 2, Status::Unavailable("connection refused"));
  fake_.Queue(ExtractTask(7));
  RunUntil([&] { return !fake_.Completions().empty(); });
  EXPECT_EQ(fake_.Calls("complete"), 3);
  ASSERT_EQ(fake_.Completions().size(), 1u);
  EXPECT_TRUE(fake_.Completions()[0].second.success);
}

TEST_F(WorkerLoopTest, AnUploadCutOffIsResumedFromWhatArrived) {
  fake_.FailNext("upload", 1, Status::Unavailable("connection reset"));
  fake_.Queue(ExtractTask(8));
  RunUntil([&] { return !fake_.Completions().empty(); });
  EXPECT_GE(fake_.Calls("upload_state"), 1);  // asked where to go on
  ASSERT_EQ(fake_.Completions().size(), 1u);
  EXPECT_TRUE(fake_.Completions()[0].second.success);
}

TEST_F(WorkerLoopTest, AnUnreachableCoordinatorIsAskedAgainForWork) {
  fake_.FailNext("lease", 3, Status::Unavailable("connection refused"));
  fake_.Queue(ExtractTask(9));
  RunUntil([&] { return !fake_.Completions().empty(); });
  EXPECT_GE(fake_.Calls("lease"), 4);
  ASSERT_EQ(fake_.Completions().size(), 1u);
}

TEST_F(WorkerLoopTest, AWorkerWhoseTokenIsRefusedStops) {
  fake_.FailNext("lease", 1, Status::PermissionDenied("bad token"));
  fake_.Queue(ExtractTask(10));
  Worker worker(fake_.Factory(), Options(), launcher_, ports_, nullptr);
  EXPECT_EQ(worker.Run(), 0);  // returns by itself
  EXPECT_EQ(fake_.Calls("lease"), 1);
  EXPECT_TRUE(fake_.Completions().empty());
}

TEST_F(WorkerLoopTest, ATaskOfALeaseReplyThatCannotBeReadIsReportedFailed) {
  fake_.QueueRefused({7, "attempt-7", true, "/tasks/0/kind: must be match, extract or train"});
  fake_.QueueRefused({std::nullopt, "", false, "/tasks/1: not an object"});  // its lease expires
  RunUntil([&] { return !fake_.Completions().empty(); });
  const auto done = fake_.Completions();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].first, 7);
  EXPECT_FALSE(done[0].second.success);
  EXPECT_EQ(done[0].second.error,
            "the worker cannot read this task: /tasks/0/kind: must be match, extract or train");
}

TEST_F(WorkerLoopTest, EveryLeaseIsRenewedInOneHeartbeat) {
  // The third beat, while both tasks are held (a later one may come after
  // the first of them completed).
  msg::WorkerHeartbeat beat;
  RunHeld([&] {
    const bool third = fake_.Calls("heartbeat_all") >= 3;
    beat = fake_.LastBeat();
    return third;
  });
  EXPECT_EQ(fake_.Calls("heartbeat"), 0);
  EXPECT_EQ(beat.worker, "w1");
  ASSERT_EQ(beat.leases.size(), 2u);
  EXPECT_EQ(beat.leases[0].task + beat.leases[1].task, 11);  // tasks 5 and 6
  EXPECT_THAT(beat.leases[0].attempt_id, ::testing::StartsWith("attempt-"));
}

TEST_F(WorkerLoopTest, ATaskWhoseLeaseARenewalRefusesStopsAndTheOtherGoesOn) {
  fake_.RefuseLease(5, "gone");
  RunHeld([&] { return fake_.Calls("heartbeat_all") >= 2; });
  const auto done = fake_.Completions();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].first, 6);
  for (const auto& [key, upload] : fake_.Uploads()) {
    EXPECT_EQ(key.first, 6) << "task 5 stopped, yet uploaded " << key.second;
  }
}

TEST_F(WorkerLoopTest, ACoordinatorWithoutTheWorkerHeartbeatGetsOnePerTask) {
  fake_.FailNext("heartbeat_all", 100, Status::NotFound("no route POST /v1/heartbeat"));
  RunHeld([&] { return fake_.Calls("heartbeat") >= 4; });
  EXPECT_EQ(fake_.Calls("heartbeat_all"), 1);  // asked once, then one per task
}

}  // namespace
}  // namespace kickoff::worker

namespace kickoff::worker {
namespace {

TEST_F(WorkerLoopTest, WithASharedRootTheLogIsReadInPlaceAndTheShardsAreWrittenBesideIt) {
  ShareTheLog();
  fake_.Queue(ExtractTask(5));
  EXPECT_EQ(RunUntil([&] { return fake_.Calls("complete") > 0; }), 0);
  ASSERT_TRUE(reached_);
  EXPECT_EQ(fake_.Calls("download"), 0);  // read where it is
  EXPECT_EQ(fake_.Calls("upload"), 0);
  const auto done = fake_.Completions();
  ASSERT_EQ(done.size(), 1u);
  const msg::Completion& c = done[0].second;
  EXPECT_TRUE(c.success) << c.error;
  EXPECT_TRUE(c.artifacts.empty());
  ASSERT_EQ(c.shared_artifacts.size(), 2u);  // one shard per level
  for (const msg::SharedArtifact& a : c.shared_artifacts) {
    EXPECT_EQ(a.path, "b1/t5/attempt-5/" + a.name);
    Result<FileDigest> d = Sha256File(artifact_root_ + "/" + a.path);
    ASSERT_TRUE(d.ok()) << a.path;
    EXPECT_EQ(d->sha256, a.sha256);
    EXPECT_EQ(d->size, a.size);
    EXPECT_FALSE(std::filesystem::exists(artifact_root_ + "/" + a.path + ".part"));
  }
  ASSERT_TRUE(c.result.has_value());
  EXPECT_EQ((*c.result)["log"]["id"], "match-1");
}

TEST_F(WorkerLoopTest, ALogInTheSharedRootWhoseBytesChangedFailsTheTaskSayingSo) {
  ShareTheLog(std::string(64, '0'));
  fake_.Queue(ExtractTask(5));
  RunUntil([&] { return fake_.Calls("complete") > 0; });
  ASSERT_TRUE(reached_);
  const auto done = fake_.Completions();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_FALSE(done[0].second.success);
  EXPECT_THAT(done[0].second.error, HasSubstr("kickoffd recorded"));
  EXPECT_THAT(done[0].second.error, HasSubstr(std::string(64, '0')));
}

TEST_F(WorkerLoopTest, APathFromKickoffdOutsideTheLayoutIsNotRead) {
  ShareTheLog();
  fake_.StoreShared(
      1, {"game.rcg.gz", 5, std::string(64, '0'), "shared", "../../etc/passwd", "digest"});
  fake_.Queue(ExtractTask(5));
  RunUntil([&] { return fake_.Calls("complete") > 0; });
  ASSERT_TRUE(reached_);
  const auto done = fake_.Completions();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_THAT(done[0].second.error,
              HasSubstr("\"../../etc/passwd\" is not a path of the artifact root's layout"));
}

TEST_F(WorkerLoopTest, TheWorkerAndKickoffdMustSeeTheSameRoot) {
  const std::string root = dir_.File("root");
  client::ApiFactory connect = fake_.Factory();
  std::unique_ptr<client::CoordinatorApi> api = connect();
  EXPECT_THAT(CheckArtifactRoot(*api, root, 0ms).message(),
              HasSubstr(".kickoff-root does not exist"));
  const std::string id = artifact_root::OpenOrCreate(root).value();
  EXPECT_THAT(CheckArtifactRoot(*api, root, 0ms).message(),
              HasSubstr("kickoffd runs without --artifact-root"));
  fake_.SetArtifactRoot(std::string(32, 'f'));
  EXPECT_THAT(CheckArtifactRoot(*api, root, 0ms).message(),
              HasSubstr("they are not the same directory"));
  fake_.SetArtifactRoot(id);
  fake_.FailNext("health", 2, Status::Unavailable("down"));
  // Asked again while kickoffd is away, every 500 ms of the (fake) clock.
  EXPECT_TRUE(CheckArtifactRoot(*api, root, 5s, clock_).ok());
  EXPECT_EQ(fake_.Calls("health"), 5);
}

}  // namespace
}  // namespace kickoff::worker
