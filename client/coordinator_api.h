// CoordinatorApi: kickoffd's API as typed calls, one a route of
// client/routes.h, each answer read into its type of core/messages.h (a reply
// that cannot be read is an error naming where, as the strict reader says).
// The worker and the CLI talk to kickoffd only through it.
//
// HttpCoordinator is the real one, over ApiClient (one connection, so one
// per thread: the worker's threads each make their own with an ApiFactory);
// tests/support/fake_coordinator.h is an in-memory one for tests of the
// worker without sockets. Errors are ApiClient's: Unavailable when kickoffd
// cannot be reached, else the Status of its HTTP answer.
#ifndef KICKOFF_CLIENT_COORDINATOR_API_H_
#define KICKOFF_CLIENT_COORDINATOR_API_H_

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "client/api_client.h"
#include "client/routes.h"
#include "core/messages.h"
#include "core/status.h"

namespace kickoff::client {

class CoordinatorApi {
 public:
  virtual ~CoordinatorApi() = default;

  // ---- The worker's calls ----
  virtual Result<msg::LeaseReply> Lease(const msg::LeaseRequest& ask) = 0;
  virtual Result<msg::HeartbeatReply> Heartbeat(int64_t task, const std::string& attempt_id) = 0;
  // Every lease of a worker in one request. NotFound (no such route) from a
  // kickoffd older than it: the worker then beats each task on its own.
  virtual Result<msg::WorkerHeartbeatReply> HeartbeatAll(const msg::WorkerHeartbeat& beat) = 0;
  virtual Status Release(int64_t task, const std::string& attempt_id) = 0;
  virtual Status Complete(int64_t task, const msg::Completion& done) = 0;
  virtual Result<msg::UploadState> UploadState(int64_t task, const std::string& name,
                                               const std::string& attempt_id) = 0;
  // PUT the file's bytes from put.offset to its end: the whole file, or its
  // rest (put.size and put.sha256 are the whole file's).
  virtual Status Upload(const routes::ArtifactPut& put, const std::string& path) = 0;
  // PUT the bytes from put.offset to `end` of a file still growing
  // (put.partial): what kickoffd holds of it then.
  virtual Result<msg::PartReceived> UploadPart(const routes::ArtifactPut& put,
                                               const std::string& path, uint64_t end) = 0;
  // GET an artifact into path (written to path.part, then renamed).
  virtual Status Download(int64_t task, const std::string& name, const std::string& path) = 0;
  // Where a stored artifact is (in the shared artifact root, or kickoffd's).
  virtual Result<msg::ArtifactInfo> ArtifactInfo(int64_t task, const std::string& name) = 0;
  // GET /v1/health: with the id of kickoffd's shared artifact root.
  virtual Result<msg::Health> Health() = 0;
  // A one-time code for the dashboard's login (POST /v1/ui/codes).
  virtual Result<msg::UiCode> UiCode() = 0;
  virtual Result<msg::DatasetList> Datasets(const routes::DatasetQuery& q) = 0;

  // ---- The CLI's calls ----
  // submission: {"spec", "teams", "server", "label"?} (cli/api_commands.cc).
  virtual Result<msg::Submitted> Submit(const nlohmann::json& submission) = 0;
  virtual Result<msg::BatchList> Batches(int64_t last, const std::optional<std::string>& label) = 0;
  virtual Result<msg::BatchStatus> Batch(const std::string& id) = 0;
  virtual Result<msg::BatchResults> Results(const std::string& id) = 0;
  // action "cancel" (key "cancelled_tasks") or "retry" ("requeued_tasks").
  virtual Result<msg::BatchChanged> ChangeBatch(const std::string& id, const std::string& action,
                                                const std::string& key) = 0;
  virtual Result<msg::ModelList> Models(const routes::ModelQuery& q) = 0;
};

// Makes the API for one thread.
using ApiFactory = std::function<std::unique_ptr<CoordinatorApi>()>;

class HttpCoordinator : public CoordinatorApi {
 public:
  explicit HttpCoordinator(Endpoint endpoint) : http_(std::move(endpoint)) {}

  Result<msg::LeaseReply> Lease(const msg::LeaseRequest& ask) override;
  Result<msg::HeartbeatReply> Heartbeat(int64_t task, const std::string& attempt_id) override;
  Result<msg::WorkerHeartbeatReply> HeartbeatAll(const msg::WorkerHeartbeat& beat) override;
  Status Release(int64_t task, const std::string& attempt_id) override;
  Status Complete(int64_t task, const msg::Completion& done) override;
  Result<msg::UploadState> UploadState(int64_t task, const std::string& name,
                                       const std::string& attempt_id) override;
  Status Upload(const routes::ArtifactPut& put, const std::string& path) override;
  Result<msg::PartReceived> UploadPart(const routes::ArtifactPut& put, const std::string& path,
                                       uint64_t end) override;
  Status Download(int64_t task, const std::string& name, const std::string& path) override;
  Result<msg::ArtifactInfo> ArtifactInfo(int64_t task, const std::string& name) override;
  Result<msg::Health> Health() override;
  Result<msg::UiCode> UiCode() override;
  Result<msg::DatasetList> Datasets(const routes::DatasetQuery& q) override;
  Result<msg::Submitted> Submit(const nlohmann::json& submission) override;
  Result<msg::BatchList> Batches(int64_t last, const std::optional<std::string>& label) override;
  Result<msg::BatchStatus> Batch(const std::string& id) override;
  Result<msg::BatchResults> Results(const std::string& id) override;
  Result<msg::BatchChanged> ChangeBatch(const std::string& id, const std::string& action,
                                        const std::string& key) override;
  Result<msg::ModelList> Models(const routes::ModelQuery& q) override;

  ApiClient& http() { return http_; }

 private:
  ApiClient http_;
};

// An ApiFactory of HttpCoordinators to endpoint.
ApiFactory HttpApiFactory(Endpoint endpoint);

}  // namespace kickoff::client

#endif  // KICKOFF_CLIENT_COORDINATOR_API_H_
