#include "worker/worker_host.h"

#include <unistd.h>

namespace kickoff::worker {

WorkerHost::WorkerHost(int first_port, int end_port)
    : launcher_(SelfDirectory()), ports_(first_port, end_port, PortAllocator::DefaultLockDir()) {}

Result<std::unique_ptr<WorkerHost>> WorkerHost::Start(int first_port, int end_port) {
  if (::access(HolderPath().c_str(), X_OK) != 0) {  // else every match would fail to start
    return Status::NotFound(HolderPath() +
                            ": no process holder next to this program (kickoff-hold is built "
                            "with kickoff-worker; install them together)");
  }
  std::unique_ptr<WorkerHost> host(new WorkerHost(first_port, end_port));
  KICKOFF_RETURN_IF_ERROR(host->reaper_.Start());
  return host;
}

std::unique_ptr<Worker> WorkerHost::MakeWorker(client::Endpoint coordinator,
                                               WorkerOptions options) {
  return std::make_unique<Worker>(std::move(coordinator), std::move(options), launcher_, ports_,
                                  &reaper_);
}

}  // namespace kickoff::worker
