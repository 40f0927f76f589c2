// Worker: the loop of a kickoff-worker. Leases up to `slots` tasks at once
// from a coordinator, runs each on its own thread, heartbeats them, uploads
// their artifacts and reports results with the attempt id. It runs match
// tasks (MatchRunner) and extract tasks (a finished match's log into
// dataset shards, uploaded as the task's artifacts) and train tasks (a
// batch's shards of one team and level into a model and its metrics).
//
// Stop(): the first call stops leasing and lets running matches finish; the
// second cancels them and gives their leases back (a match that fails
// meanwhile is given back too, not reported); StopLevel says which. The
// executors of the three task kinds are in task_executors.h, their
// deliveries in delivery.h. Uploads and completions are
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

#include "client/coordinator_api.h"
#include "core/messages.h"
#include "core/task_payloads.h"
#include "trainer/train_job.h"
#include "worker/growing_upload.h"
#include "worker/host.h"
#include "worker/match_runner.h"
#include "worker/task_env.h"
#include "worker/task_executors.h"

namespace kickoff::worker {

// How far a worker has been told to stop (Worker::Stop).
enum class StopLevel {
  kRunning,     // leasing
  kDraining,    // no new tasks; running ones finish
  kGivingBack,  // running tasks cancelled, their leases given back
  kStopped,     // nothing runs any more: Run() is returning
};

class Worker {
 public:
  // connect makes the API for each of the worker's threads (HttpApiFactory,
  // or tests/support/fake_coordinator.h's).
  Worker(client::ApiFactory connect, WorkerOptions options, ProcessLauncher& launcher,
         PortAllocator& ports, GroupReaper* reaper);
  Worker(client::Endpoint coordinator, WorkerOptions options, ProcessLauncher& launcher,
         PortAllocator& ports, GroupReaper* reaper)
      : Worker(client::HttpApiFactory(std::move(coordinator)), std::move(options), launcher, ports,
               reaper) {}
  ~Worker();

  int Run();
  // Draining at the first call, giving back from the second on.
  // Thread-safe, async-signal-unsafe: call from a normal thread.
  void Stop();
  StopLevel stop_level() const { return stop_; }

 private:
  // Raises the stop level to at least `level`; returns the level now.
  StopLevel RaiseStop(StopLevel level);
  // One lease request for up to `free` tasks, each started on its thread.
  enum class Leased { kSome, kNone, kFailed, kRefused };
  Leased LeaseAndStart(client::CoordinatorApi& api, int free);
  // Reports the tasks of a lease reply this worker cannot read.
  void ReportRefused(client::CoordinatorApi& api, const std::vector<msg::RefusedTask>& refused);
  void Start(const msg::LeasedTask& lease);
  void RunTask(RunningTask* task, const msg::LeasedTask& lease);
  void Heartbeats();
  // Renews the leases of the running tasks; false when the coordinator
  // cannot be reached.
  bool BeatOnce(client::CoordinatorApi& api);
  // The leases of `beats` in one request (POST /v1/heartbeat), each task once;
  // the rest go to *singles. False when the coordinator cannot be reached;
  // nullopt when it has no such route (then every beat goes one by one).
  std::optional<bool> BeatAll(client::CoordinatorApi& api,
                              const std::vector<std::pair<RunningTask*, std::string>>& beats,
                              std::vector<std::pair<RunningTask*, std::string>>* singles);
  // Stops a task whose heartbeat was refused with code (gone or conflict).
  void Refused(RunningTask& task, StatusCode code, const std::string& why);
  void Reap();
  // Whether the work directory has the free space a task needs (warns, at
  // most once a minute, when not).
  bool EnoughDisk(const std::string& dir);

  client::ApiFactory connect_;
  WorkerOptions options_;
  TaskEnv env_;
  std::atomic<StopLevel> stop_{StopLevel::kRunning};
  std::atomic<int64_t> lease_ms_{60'000};
  bool low_disk_ = false;  // the last check found too little space
  // Whether the coordinator takes every lease in one heartbeat (heartbeat
  // thread only).
  bool batched_heartbeats_ = true;
  SteadyClock::time_point last_disk_warning_;
  std::mutex mu_;
  // By attempt id: a task whose lease expired can come back to this worker
  // (a new attempt) while its old attempt is still winding down.
  std::map<std::string, std::unique_ptr<RunningTask>> active_;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_WORKER_LOOP_H_
