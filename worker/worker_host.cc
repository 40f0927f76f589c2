#include "worker/worker_host.h"

namespace kickoff::worker {

WorkerHost::WorkerHost(int first_port, int end_port)
    : launcher_(SelfDirectory()), ports_(first_port, end_port, PortAllocator::DefaultLockDir()) {}

Result<std::unique_ptr<WorkerHost>> WorkerHost::Start(int first_port, int end_port) {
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
