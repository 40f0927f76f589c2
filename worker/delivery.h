// How a task's work reaches the coordinator: its artifacts (an interrupted
// upload resumed where it stopped, the rest of a log that went in parts) and
// its completion, each tried again while the coordinator cannot be reached,
// until the task is cancelled or WorkerOptions::retry_for has passed.
#ifndef KICKOFF_WORKER_DELIVERY_H_
#define KICKOFF_WORKER_DELIVERY_H_

#include <chrono>
#include <string>

#include "client/coordinator_api.h"
#include "core/messages.h"
#include "core/status.h"
#include "worker/growing_upload.h"
#include "worker/task_env.h"

namespace kickoff::worker {

// Every wait here is on options.clock.
//
// PUTs one artifact of the task's attempt. Before each new try it asks how
// much of the file arrived and sends only the rest (nothing when it was
// stored whole). With `parts` (the file went in parts while it was
// written), only what the parts did not carry is sent and hashed.
Status UploadArtifact(client::CoordinatorApi& api, const WorkerOptions& options,
                      const RunningTask& task, const std::string& name, const std::string& path,
                      GrowingUpload* parts = nullptr);

// Writes one artifact of the task's attempt into the shared artifact root
// (options.artifact_root): copied to b<batch>/t<task>/<attempt>/NAME.part,
// hashed on the way, fsynced, renamed to NAME, its directory fsynced. What
// the completion names in "shared_artifacts".
Result<msg::SharedArtifact> PlaceArtifact(const WorkerOptions& options, const RunningTask& task,
                                          const std::string& name, const std::string& path);

// One artifact delivered as the worker does it: placed in the shared root
// when it has one, else uploaded (with `parts`, see UploadArtifact); added
// to `done` (its artifacts or shared_artifacts) when it arrived.
Status DeliverArtifact(client::CoordinatorApi& api, const WorkerOptions& options,
                       const RunningTask& task, const std::string& name, const std::string& path,
                       msg::Completion& done, GrowingUpload* parts = nullptr);

// An artifact of another task, to read: in place when kickoffd recorded it
// in the shared root and the worker has that root (its size and sha256
// checked first), else downloaded to `download_to`. The path to read.
Result<std::string> FetchArtifact(client::CoordinatorApi& api, const WorkerOptions& options,
                                  int64_t task, const std::string& name,
                                  const std::string& download_to);

// With --artifact-root: the root's id (DIR/.kickoff-root) must be the one
// kickoffd reports, so that both see the same directory. Tried again while
// kickoffd cannot be reached, for up to `wait` on `clock` (every 500 ms).
Status CheckArtifactRoot(client::CoordinatorApi& api, const std::string& root,
                         std::chrono::milliseconds wait, SteadyClock& clock = SteadyClock::Real());

// POSTs the completion. `completing` is set first: from then on a refused
// heartbeat can be the coordinator answering after it stored it.
void SendCompletion(client::CoordinatorApi& api, const WorkerOptions& options, RunningTask& task,
                    const msg::Completion& done);

// The task failed with `why` (logged as a warning of `what`).
void SendFailure(client::CoordinatorApi& api, const WorkerOptions& options, RunningTask& task,
                 const std::string& what, const std::string& why);

// Gives the task's lease back when the worker is stopping with its leases
// given back (else the task is simply dropped and its lease expires).
void GiveBackOnStop(client::CoordinatorApi& api, const WorkerOptions& options, RunningTask& task);

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_DELIVERY_H_
