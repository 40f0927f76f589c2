// WorkerHost: what a worker process runs its Worker with, as kickoff-worker
// and the local slots of `kickoff run` both set it up: the group reaper
// (forked before any thread of the process exists, so it must come first),
// the launcher of the programs next to the kickoff binaries, and the port
// blocks (locked host-wide under PortAllocator::DefaultLockDir()).
#ifndef KICKOFF_WORKER_WORKER_HOST_H_
#define KICKOFF_WORKER_WORKER_HOST_H_

#include <memory>

#include "client/api_client.h"
#include "core/status.h"
#include "worker/group_reaper.h"
#include "worker/port_allocator.h"
#include "worker/process.h"
#include "worker/worker_loop.h"

namespace kickoff::worker {

class WorkerHost {
 public:
  // Checks that the process holder (kickoff-hold) is there and starts the
  // reaper. Call before any thread of the process is started.
  static Result<std::unique_ptr<WorkerHost>> Start(int first_port = kDefaultFirstPort,
                                                   int end_port = kDefaultEndPort);

  // A worker of this host's launcher, ports and reaper.
  std::unique_ptr<Worker> MakeWorker(client::Endpoint coordinator, WorkerOptions options);

 private:
  WorkerHost(int first_port, int end_port);

  GroupReaper reaper_;
  PosixLauncher launcher_;
  PortAllocator ports_;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_WORKER_HOST_H_
