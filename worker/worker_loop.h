// Worker: the loop of a kickoff-worker. Leases up to `slots` tasks at once
// from a coordinator, runs each on its own thread, heartbeats them, uploads
// their artifacts and reports results with the attempt id. It runs match
// tasks (MatchRunner) and extract tasks (a finished match's log into
// dataset shards, uploaded as the task's artifacts) and train tasks (a
// batch's shards of one team and level into a model and its metrics).
//
// Stop(): the first call stops leasing and lets running matches finish; the
// second cancels them and gives their leases back (a match that fails
// meanwhile is given back too, not reported). Uploads and completions are
// tried again while the coordinator cannot be reached, an interrupted upload
// resumed where it stopped; nothing is leased while the work directory is
// short of disk. A task whose heartbeat is
// refused (its batch was cancelled, or the lease was lost) is cancelled.
// Run() returns when nothing runs any more after a stop.
#ifndef KICKOFF_WORKER_WORKER_LOOP_H_
#define KICKOFF_WORKER_WORKER_LOOP_H_

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "client/api_client.h"
#include "core/messages.h"
#include "core/task_payloads.h"
#include "trainer/train_job.h"
#include "worker/growing_upload.h"
#include "worker/match_runner.h"

namespace kickoff::worker {

struct WorkerOptions {
  std::string name;  // worker id in leases
  int slots = 1;
  std::string work_dir;  // run directories live in work_dir/name/
  std::chrono::milliseconds poll{300};
  std::vector<std::string> kinds = {"match", "extract", "train"};  // task kinds it leases
  // Each slot's matches run on their own share of the worker's CPUs (see
  // SlotCpus): a minisim or rcssserver match passes a datagram per player
  // and cycle between its processes, cheaper when they share a core.
  bool pin_cpus = false;
  // How long an upload or a completion is tried again while the
  // coordinator cannot be reached (a lease lost meanwhile ends it sooner).
  std::chrono::seconds retry_for{1800};
  // Nothing is leased while the work directory has less free space.
  int64_t min_free_bytes = int64_t{1} << 30;
  // A match's compressed logs go to the coordinator in parts while they
  // grow (GrowingUpload): looked at every part_period, a part once it has
  // part_bytes new; at the end only the rest is left. 0 sends them whole.
  int64_t part_bytes = int64_t{512} << 10;
  std::chrono::milliseconds part_period{1'000};
  RunnerOptions runner;
};

// This machine's host name ("" when unknown).
std::string HostName();
// Bytes free to unprivileged users in dir's filesystem; -1 when unknown.
int64_t FreeBytes(const std::string& dir);

// The CPUs of slot `slot` of `slots`: an equal, contiguous share of
// `allowed`; empty (no pinning) when there are fewer CPUs than slots or one slot.
std::vector<int> SlotCpus(const std::vector<int>& allowed, int slots, int slot);
// The CPUs this process may run on.
std::vector<int> AllowedCpus();

// A match task's job, from its payload (see Coordinator::Submit); the
// models' files are set once they are downloaded.
MatchJob MatchJobOf(const msg::MatchPayload& payload, const std::string& run_dir);

// A train task's job, from its payload: team, level, network shape, epochs,
// seed, sample cap; no shards or paths yet.
trainer::TrainJob TrainJobOf(const msg::TrainPayload& payload);

class Worker {
 public:
  Worker(client::Endpoint coordinator, WorkerOptions options, ProcessLauncher& launcher,
         PortAllocator& ports, GroupReaper* reaper);
  ~Worker();

  int Run();
  void Stop();  // thread-safe, async-signal-unsafe: call from a normal thread
  int stops() const { return stops_; }

 private:
  struct Active {
    int64_t id;
    std::string attempt_id;
    std::atomic<bool> cancel{false};
    std::atomic<bool> done{false};
    std::atomic<bool> completing{false};  // its completion is being sent
    bool released_on_stop = false;
    int slot = 0;  // which of the worker's slots it occupies
    std::thread thread;
  };

  void RunTask(Active* task, const msg::LeasedTask& lease);
  void RunMatch(Active* task, const nlohmann::json& payload, const std::string& run_dir);
  void RunExtract(Active* task, const nlohmann::json& payload, const std::string& run_dir);
  void RunTrain(Active* task, const nlohmann::json& payload, const std::string& run_dir);
  void Heartbeats();
  void Reap();
  // Whether the work directory has the free space a task needs (warns, at
  // most once a minute, when not).
  bool EnoughDisk(const std::string& dir);

  client::Endpoint endpoint_;
  WorkerOptions options_;
  ProcessLauncher& launcher_;
  PortAllocator& ports_;
  GroupReaper* reaper_;
  std::atomic<int> stops_{0};
  std::atomic<int64_t> lease_ms_{60'000};
  bool low_disk_ = false;  // the last check found too little space
  std::chrono::steady_clock::time_point last_disk_warning_;
  std::mutex mu_;
  // By attempt id: a task whose lease expired can come back to this worker
  // (a new attempt) while its old attempt is still winding down.
  std::map<std::string, std::unique_ptr<Active>> active_;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_WORKER_LOOP_H_
