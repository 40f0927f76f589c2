// FakeCoordinator: kickoffd's worker API in memory (client::CoordinatorApi),
// for tests of the worker's loop and delivery without sockets or a database,
// as FakeLauncher is for the match runner. The HTTP side has its own tests
// against the real kickoffd (tests/integration).
//
// Tasks queued with Queue() are handed out by Lease() in order, to the kinds
// asked for; artifacts put with Store() are what Download() gives; uploads
// are kept by task and name, completions, releases and heartbeats recorded.
// FailNext(call, n, status) makes the next n calls of one method fail (a
// coordinator that cannot be reached, a refused token). Thread-safe: every
// connection of Factory() is one more client of the same fake.
#ifndef KICKOFF_TESTS_SUPPORT_FAKE_COORDINATOR_H_
#define KICKOFF_TESTS_SUPPORT_FAKE_COORDINATOR_H_

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "client/coordinator_api.h"

namespace kickoff::testing {

class FakeCoordinator {
 public:
  struct Upload {
    std::string bytes;
    bool complete = false;
    std::string sha256;  // as declared by the final upload
  };

  void Queue(msg::LeasedTask task);
  // Refused tasks the next lease reply carries (a reply the worker could not
  // fully read).
  void QueueRefused(msg::RefusedTask refused);
  void Store(int64_t task, const std::string& name, std::string bytes);
  // An artifact in the shared artifact root, as ArtifactInfo() tells it.
  void StoreShared(int64_t task, msg::ArtifactInfo info);
  // The id Health() reports for kickoffd's artifact root ("" for none).
  void SetArtifactRoot(const std::string& id);
  void SetDatasets(msg::DatasetList datasets);
  // call: "lease", "heartbeat", "heartbeat_all", "release", "complete",
  // "upload_state", "upload", "upload_part", "download", "artifact_info",
  // "health" or "datasets".
  void FailNext(const std::string& call, int n, Status status);
  // The lease time of replies (60 s unless set): the worker beats every
  // quarter of it, every 200 ms at least.
  void SetLeaseMs(int64_t lease_ms);
  // While held, downloads wait: a task that needs one stays running.
  void HoldDownloads(bool hold);
  // Heartbeats of the task are refused from now on, with error "gone",
  // "conflict" or "not_found" (msg::LeaseRefusal).
  void RefuseLease(int64_t task, const std::string& error);
  // What the last POST /v1/heartbeat carried.
  msg::WorkerHeartbeat LastBeat() const;

  int Calls(const std::string& call) const;
  std::vector<std::pair<int64_t, msg::Completion>> Completions() const;
  std::map<std::pair<int64_t, std::string>, Upload> Uploads() const;
  std::vector<int64_t> Releases() const;
  // Waits until pred() holds (looked at after each call, and every 10 ms),
  // or timeout.
  bool WaitUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout) const;

  client::ApiFactory Factory();

 private:
  class Connection;
  // The status the call fails with now, if FailNext said so; counts it.
  Status Enter(const std::string& call);
  Status StoreUpload(const client::routes::ArtifactPut& put, const std::string& path,
                     std::optional<uint64_t> end, int64_t* received);

  mutable std::mutex mu_;
  mutable std::condition_variable changed_;
  std::deque<msg::LeasedTask> queued_;
  std::vector<msg::RefusedTask> refused_;
  std::map<std::pair<int64_t, std::string>, std::string> stored_;
  std::map<std::pair<int64_t, std::string>, msg::ArtifactInfo> shared_;
  std::string artifact_root_;
  std::map<std::pair<int64_t, std::string>, Upload> uploads_;
  std::vector<std::pair<int64_t, msg::Completion>> completions_;
  std::vector<int64_t> releases_;
  std::map<std::string, int> calls_;
  std::map<std::string, std::pair<int, Status>> failing_;
  msg::DatasetList datasets_;
  int64_t lease_ms_ = 60'000;
  bool hold_downloads_ = false;
  std::map<int64_t, std::string> refused_leases_;
  msg::WorkerHeartbeat last_beat_;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_FAKE_COORDINATOR_H_
