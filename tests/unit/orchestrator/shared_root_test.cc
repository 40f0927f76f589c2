// The Coordinator with a shared artifact root (shared_root.h): what a
// completion may name there, where it is recorded and read, which attempt
// directories go and when, and the digests checked on the verifier's thread.
#include "orchestrator/shared_root.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "core/artifact_root.h"
#include "core/sha256.h"
#include "core/strict_json.h"
#include "orchestrator/coordinator.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using kickoff::testing::SourcePath;
using nlohmann::json;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

// Two matches without follow-ups.
json Body() {
  json spec = *ReadStrictJsonFile(SourcePath("configs/matchups/dataset-helios2017.json"));
  spec["matchups"] = json::array({spec["matchups"][0]});
  spec["matchups"][0]["rounds"] = 1;
  spec.erase("extract");
  spec.erase("train");
  spec.erase("report");
  return {{"spec", spec},
          {"teams", *ReadStrictJsonFile(SourcePath("configs/teams/minisim.json"))},
          {"server", *ReadStrictJsonFile(SourcePath("configs/servers/minisim.json"))}};
}

class SharedRootTest : public ::testing::Test {
 protected:
  void SetUp() override { Open(); }

  void Open(bool with_root = true) {
    c_.reset();
    CoordinatorOptions o;
    o.lease_ms = 1000;
    if (with_root) {
      o.artifact_root = root_;
    }
    auto c = Coordinator::Open(dir_.File("data"), o);
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    c_ = std::move(c).value();
  }

  int64_t Submit() {
    auto r = c_->Submit(Body(), ++now_);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? (*r)["id"].get<int64_t>() : 0;
  }
  json LeaseOne() {
    auto r = c_->Lease(json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}}, now_);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() && !(*r)["tasks"].empty() ? (*r)["tasks"][0] : json();
  }
  // Writes NAME under the attempt's directory, as a worker does; the
  // completion's entry for it.
  json Write(const json& task, const std::string& name, const std::string& bytes) {
    const std::string rel =
        artifact_root::PathOf(task["batch"].get<int64_t>(), task["id"].get<int64_t>(),
                              task["attempt_id"].get<std::string>(), name);
    fs::create_directories(fs::path(root_ + "/" + rel).parent_path());
    std::ofstream(root_ + "/" + rel, std::ios::binary) << bytes;
    return {{"name", name}, {"path", rel}, {"size", bytes.size()}, {"sha256", Sha256Hex(bytes)}};
  }
  Result<json> Complete(const json& task, const std::vector<json>& shared, bool success = true) {
    return c_->Complete(task["id"].get<int64_t>(),
                        {{"attempt_id", task["attempt_id"]},
                         {"success", success},
                         {"shared_artifacts", json(shared)}},
                        ++now_);
  }
  std::string AttemptDir(const json& task) {
    return root_ + "/" +
           artifact_root::AttemptDir(task["batch"].get<int64_t>(), task["id"].get<int64_t>(),
                                     task["attempt_id"].get<std::string>());
  }

  kickoff::testing::TempDir dir_;
  std::string root_ = dir_.File("shared");
  std::unique_ptr<Coordinator> c_;
  int64_t now_ = 1'000'000;
};

TEST_F(SharedRootTest, ACompletionRecordsTheFilesWhereTheyAreAndNothingGoesThroughData) {
  Submit();
  const json t = LeaseOne();
  const json a = Write(t, "game.rcg.gz", "the game log");
  auto r = Complete(t, {a});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ((*r)["state"], "done");
  const int64_t id = t["id"].get<int64_t>();
  Result<msg::ArtifactInfo> info = c_->ArtifactInfo(id, "game.rcg.gz");
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->location, "shared");
  EXPECT_EQ(info->path, a["path"]);
  EXPECT_EQ(info->verified, "size");  // no verifier running
  EXPECT_EQ(info->sha256, Sha256Hex("the game log"));
  Result<rooted::Opened> f = c_->OpenArtifact(id, "game.rcg.gz");
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_EQ(rooted::HashFile(f->fd, nullptr, 0)->sha256, Sha256Hex("the game log"));
  EXPECT_FALSE(fs::exists(dir_.File("data/artifacts/" + std::to_string(id))));
  // The root's id is what the worker compares with its own.
  EXPECT_EQ(artifact_root::ReadId(root_).value(), c_->shared_root()->id());
}

TEST_F(SharedRootTest, WhatIsNotWhereTheLayoutSaysOrNotWhatWasDeclaredIsRefusedAndTheTaskStays) {
  Submit();
  const json t = LeaseOne();
  json a = Write(t, "game.rcg.gz", "0123456789");
  auto refused = [&](const json& entry, const std::string& why) {
    auto r = Complete(t, {entry});
    ASSERT_FALSE(r.ok()) << why;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(r.status().message(), HasSubstr(why));
    EXPECT_THAT(r.status().message(), ::testing::Not(HasSubstr(root_)));  // no path of kickoffd's
  };
  json other = a;
  other["path"] = "b1/t1/another-attempt/game.rcg.gz";
  refused(other, "/shared_artifacts/0/path: \"b1/t1/another-attempt/game.rcg.gz\" is not");
  other["path"] = "../../etc/passwd";
  refused(other, "/shared_artifacts/0/path");
  other = a;
  other["size"] = 11;
  refused(other, "/shared_artifacts/0/size: ");
  json missing = Write(t, "other.rcl.gz", "x");
  missing["name"] = "game.rcl.gz";  // never written
  missing["path"] = fs::path(a["path"].get<std::string>()).parent_path().string() + "/game.rcl.gz";
  refused(missing,
          "game.rcl.gz: no such file or directory in kickoffd's artifact root (is its "
          "--artifact-root the directory the worker wrote to?)");
  // A link in place of the file, or of the attempt's directory.
  const std::string file = root_ + "/" + a["path"].get<std::string>();
  fs::rename(file, file + ".real");
  fs::create_symlink(file + ".real", file);
  refused(a, "a symbolic link");
  fs::remove(file);
  fs::rename(file + ".real", file);
  const std::string dir = AttemptDir(t);
  fs::rename(dir, dir + ".real");
  fs::create_directory_symlink(dir + ".real", dir);
  refused(a, "a symbolic link");
  fs::remove(dir);
  fs::rename(dir + ".real", dir);
  // Nothing was recorded; the lease still holds, and the right entry completes.
  EXPECT_EQ(c_->ArtifactInfo(t["id"].get<int64_t>(), "game.rcg.gz").status().code(),
            StatusCode::kNotFound);
  auto r = Complete(t, {a});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
}

TEST_F(SharedRootTest, AKickoffdWithoutARootRefusesSharedArtifactsAndSaysHowToFixIt) {
  Submit();
  const json t = LeaseOne();
  const json a = Write(t, "game.rcg.gz", "log");
  Open(false);
  auto r = Complete(t, {a});
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(),
              HasSubstr("/shared_artifacts: this kickoffd runs without --artifact-root"));
}

TEST_F(SharedRootTest, AttemptsThatCanNoLongerCompleteLoseTheirDirectoriesAndTheRecordedOneStays) {
  const int64_t batch = Submit();
  // Attempt 1 writes and its lease expires: its directory goes with it.
  const json first = LeaseOne();
  Write(first, "game.rcg.gz", "first");
  now_ += 5'000;
  ASSERT_EQ(c_->ReapExpired(now_).value(), 1);
  EXPECT_FALSE(fs::exists(AttemptDir(first)));
  // Attempt 2 of the same task fails: its directory goes at the failure.
  const json second = LeaseOne();
  ASSERT_EQ(second["id"], first["id"]);
  const json failed = Write(second, "game.rcg.gz", "second");
  ASSERT_TRUE(Complete(second, {failed}, false).ok());
  EXPECT_FALSE(fs::exists(AttemptDir(second)));
  // Attempt 3 completes; a late writer of attempt 1 (it did not know its
  // lease had gone) is cleaned up by that completion.
  const json third = LeaseOne();
  ASSERT_EQ(third["id"], first["id"]);
  Write(first, "game.rcg.gz", "late");
  const json kept = Write(third, "game.rcg.gz", "third");
  ASSERT_TRUE(Complete(third, {kept}).ok());
  EXPECT_FALSE(fs::exists(AttemptDir(first)));
  EXPECT_TRUE(fs::exists(AttemptDir(third) + "/game.rcg.gz"));
  // The other match: leased, written, then the batch is cancelled.
  const json other = LeaseOne();
  Write(other, "game.rcg.gz", "other");
  ASSERT_TRUE(c_->Cancel(batch, ++now_).ok());
  EXPECT_FALSE(fs::exists(AttemptDir(other)));
  EXPECT_TRUE(fs::exists(AttemptDir(third) + "/game.rcg.gz"));
  // A restart keeps the recorded attempt, drops a stray attempt of a known
  // task, and leaves alone what is not this queue's.
  const std::string stray =
      root_ + "/" + artifact_root::AttemptDir(batch, third["id"].get<int64_t>(), "x-1");
  const std::string foreign = root_ + "/b99/t12345/a-1";
  fs::create_directories(stray);
  fs::create_directories(foreign);
  Open();
  EXPECT_FALSE(fs::exists(stray));
  EXPECT_TRUE(fs::exists(foreign));
  EXPECT_TRUE(fs::exists(AttemptDir(third) + "/game.rcg.gz"));
}

TEST_F(SharedRootTest, AReleasedLeaseLosesItsDirectoryAndTheLiveAttemptKeepsItsAcrossARestart) {
  Submit();
  const json t = LeaseOne();
  Write(t, "game.rcg.gz", "given back");
  ASSERT_TRUE(c_->Release(t["id"].get<int64_t>(), {{"attempt_id", t["attempt_id"]}}, ++now_).ok());
  EXPECT_FALSE(fs::exists(AttemptDir(t)));
  const json live = LeaseOne();
  const json a = Write(live, "game.rcg.gz", "live");
  Open();  // kickoffd restarts while the worker is about to complete
  EXPECT_TRUE(fs::exists(AttemptDir(live) + "/game.rcg.gz"));
  ASSERT_TRUE(Complete(live, {a}).ok());
}

// Runs what the verifier posts on the test's thread, as the daemon's I/O
// thread would.
class Posted {
 public:
  Coordinator::Post post() {
    return [this](std::function<void()> f) {
      std::lock_guard<std::mutex> lock(mu_);
      queue_.push_back(std::move(f));
    };
  }
  // Runs what was posted until `n` have run, for at most 10 s.
  void Run(int n) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (n > 0 && std::chrono::steady_clock::now() < until) {
      std::function<void()> f;
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (!queue_.empty()) {
          f = std::move(queue_.front());
          queue_.pop_front();
        }
      }
      if (f) {
        f();
        --n;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
  }

 private:
  std::mutex mu_;
  std::deque<std::function<void()>> queue_;
};

TEST_F(SharedRootTest, TheVerifierChecksDigestsAndABadOneIsNeverServed) {
  Submit();
  const json good = LeaseOne();
  ASSERT_TRUE(Complete(good, {Write(good, "game.rcg.gz", "good bytes")}).ok());
  const json bad = LeaseOne();
  json entry = Write(bad, "game.rcg.gz", "bad bytes!");
  entry["sha256"] = Sha256Hex("other byte");  // the same size, another digest
  ASSERT_TRUE(Complete(bad, {entry}).ok());
  // Both were recorded before the verifier ran: it takes them at its start.
  Posted posted;
  c_->StartVerifier(posted.post());
  posted.Run(2);
  c_->StopVerifier();
  EXPECT_EQ(c_->ArtifactInfo(good["id"].get<int64_t>(), "game.rcg.gz")->verified, "digest");
  EXPECT_EQ(c_->ArtifactInfo(bad["id"].get<int64_t>(), "game.rcg.gz")->verified, "mismatch");
  Result<rooted::Opened> served = c_->OpenArtifact(bad["id"].get<int64_t>(), "game.rcg.gz");
  EXPECT_EQ(served.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(served.status().message(), HasSubstr("no longer has its recorded sha256"));
  EXPECT_TRUE(c_->OpenArtifact(good["id"].get<int64_t>(), "game.rcg.gz").ok());
  EXPECT_THAT(c_->Metrics(),
              HasSubstr("kickoff_shared_artifacts_verified_total{result=\"mismatch\"} 1"));
}

TEST(ArtifactVerifierTest, AFullQueueDropsTheJobAndCountsIt) {
  kickoff::testing::TempDir dir;
  dir.Write("f", "bytes");
  const rooted::Fd root = *rooted::OpenRoot(dir.path(), "the root");
  std::mutex mu;
  std::condition_variable cv;
  bool release = false;
  std::vector<ArtifactVerifier::Outcome> seen;
  {
    ArtifactVerifier v(
        root,
        [&](ArtifactVerifier::Outcome o) {
          std::unique_lock<std::mutex> lock(mu);
          seen.push_back(std::move(o));
          cv.notify_all();
          cv.wait(lock, [&] { return release; });  // holds the thread at its first job
        },
        1);
    ArtifactVerifier::Job job{1, "f", "f", 5, Sha256Hex("bytes")};
    ASSERT_TRUE(v.Submit(job));
    {
      std::unique_lock<std::mutex> lock(mu);
      cv.wait(lock, [&] { return !seen.empty(); });
    }
    EXPECT_TRUE(v.Submit(job));   // waits in the queue
    EXPECT_FALSE(v.Submit(job));  // one more than it holds
    EXPECT_EQ(v.counters().dropped, 1);
    EXPECT_EQ(v.counters().queued, 1);
    {
      std::lock_guard<std::mutex> lock(mu);
      release = true;
    }
    cv.notify_all();
  }
  ASSERT_GE(seen.size(), 1u);
  EXPECT_EQ(seen[0].verified, "digest");
  EXPECT_EQ(VerifyArtifact(root, {1, "f", "missing", 5, Sha256Hex("bytes")}).verified, "");
  EXPECT_EQ(VerifyArtifact(root, {1, "f", "f", 5, Sha256Hex("other")}).verified, "mismatch");
}

TEST(ArtifactVerifierTest, WhatIsNotARegularFileIsAMismatchAndNeverBlocksTheThread) {
  kickoff::testing::TempDir dir;
  dir.Write("real", "bytes");
  ASSERT_EQ(::mkfifo(dir.File("fifo").c_str(), 0600), 0);
  fs::create_symlink(dir.File("real"), dir.File("link"));
  fs::create_hard_link(dir.File("real"), dir.File("hard"));
  const rooted::Fd root = *rooted::OpenRoot(dir.path(), "the root");
  std::mutex mu;
  std::condition_variable cv;
  std::vector<ArtifactVerifier::Outcome> seen;
  ArtifactVerifier v(
      root,
      [&](ArtifactVerifier::Outcome o) {
        std::lock_guard<std::mutex> lock(mu);
        seen.push_back(std::move(o));
        cv.notify_all();
      },
      10);
  // A FIFO first: a blocking open would hold the thread for ever, and the
  // others would never be checked.
  for (const char* name : {"fifo", "link", "hard"}) {
    ASSERT_TRUE(v.Submit({1, name, name, 5, Sha256Hex("bytes")}));
  }
  std::unique_lock<std::mutex> lock(mu);
  ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(10), [&] { return seen.size() == 3; }));
  EXPECT_EQ(seen[0].verified, "mismatch");
  EXPECT_THAT(seen[0].detail, HasSubstr("fifo: a FIFO"));
  EXPECT_THAT(seen[1].detail, HasSubstr("link: a symbolic link"));
  EXPECT_THAT(seen[2].detail, HasSubstr("a hard link"));
}

TEST(ArtifactVerifierTest, StopReturnsInTimeEvenWhenTheThreadIsHeldAndNeverCallsBackAfter) {
  kickoff::testing::TempDir dir;
  dir.Write("f", "bytes");
  const rooted::Fd root = *rooted::OpenRoot(dir.path(), "the root");
  std::atomic<int> calls = 0;
  std::atomic<bool> hold = true;
  auto v = std::make_unique<ArtifactVerifier>(
      root,
      [&](ArtifactVerifier::Outcome) {
        ++calls;
        while (hold) {  // stands for a read that does not return
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
      },
      10, ArtifactVerifier::Limits{.stop_wait = std::chrono::milliseconds(200)});
  ASSERT_TRUE(v->Submit({1, "f", "f", 5, Sha256Hex("bytes")}));
  ASSERT_TRUE(v->Submit({1, "f", "f", 5, Sha256Hex("bytes")}));
  while (calls == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    hold = false;
  });
  v.reset();  // waits for the call under way (300 ms), then at most 200 ms more
  release.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(calls, 1);  // the second job was never reported
}

}  // namespace
}  // namespace kickoff::orchestrator
