// What a worker's task executors (task_executors.h) get from the worker: its
// options, the task they run with the flags the worker's threads share with
// the task's thread (cancel, given back on stop, completing, done), and the
// parts every task shares (the coordinator's address, the launcher, ports).
#ifndef KICKOFF_WORKER_TASK_ENV_H_
#define KICKOFF_WORKER_TASK_ENV_H_

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "client/coordinator_api.h"
#include "core/clock.h"
#include "worker/match_runner.h"
#include "worker/port_allocator.h"
#include "worker/process.h"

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
  // The shared artifact root (core/artifact_root.h), "" for none: artifacts
  // are written there instead of uploaded (no parts then), and artifacts
  // kickoffd recorded there are read in place.
  std::string artifact_root;
  RunnerOptions runner;
  // What every wait and deadline of the worker is measured on: its loop,
  // heartbeats, delivery retries, and the matches it runs. The real steady
  // clock, or a test's (tests/support/fake_launcher.h's FakeClock,
  // tests/support/fast_clock.h); not owned, it outlives the worker.
  SteadyClock* clock = &SteadyClock::Real();
};

struct RunningTask {
  int64_t id = 0;
  int64_t batch = 0;
  std::string attempt_id;
  int slot = 0;  // which of the worker's slots it occupies
  std::string run_dir;
  // Set by the worker: the task stops (its heartbeat was refused, or the
  // worker is giving its leases back, then released_on_stop too).
  std::atomic<bool> cancel{false};
  std::atomic<bool> released_on_stop{false};
  // Set by the task: its completion is being sent; it has ended.
  std::atomic<bool> completing{false};
  std::atomic<bool> done{false};
  std::thread thread;
};

// What every executor of one worker shares.
struct TaskEnv {
  const client::ApiFactory& connect;  // the API for the calling thread
  const WorkerOptions& options;
  ProcessLauncher& launcher;
  PortAllocator& ports;
  GroupReaper* reaper;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_TASK_ENV_H_
