#include "client/coordinator_api.h"

namespace kickoff::client {
namespace {

// A JSON answer read into T: the call's error, or the type's.
template <typename T>
Result<T> Read(Result<nlohmann::json> reply, std::string_view what) {
  if (!reply.ok()) {
    return reply.status();
  }
  return T::FromJson(*reply, what);
}

Status StatusOf(const Result<nlohmann::json>& reply) {
  return reply.ok() ? Status::Ok() : reply.status();
}

}  // namespace

Result<msg::LeaseReply> HttpCoordinator::Lease(const msg::LeaseRequest& ask) {
  return Read<msg::LeaseReply>(http_.Call("POST", routes::Lease(), ask.ToJson()), "lease reply");
}

Result<msg::HeartbeatReply> HttpCoordinator::Heartbeat(int64_t task,
                                                       const std::string& attempt_id) {
  return Read<msg::HeartbeatReply>(http_.Call("POST", routes::TaskAction(task, "heartbeat"),
                                              msg::AttemptRef{attempt_id}.ToJson()),
                                   "heartbeat reply");
}

Result<msg::WorkerHeartbeatReply> HttpCoordinator::HeartbeatAll(const msg::WorkerHeartbeat& beat) {
  return Read<msg::WorkerHeartbeatReply>(http_.Call("POST", routes::Heartbeat(), beat.ToJson()),
                                         "heartbeat reply");
}

Status HttpCoordinator::Release(int64_t task, const std::string& attempt_id) {
  return StatusOf(http_.Call("POST", routes::TaskAction(task, "release"),
                             msg::AttemptRef{attempt_id}.ToJson()));
}

Status HttpCoordinator::Complete(int64_t task, const msg::Completion& done) {
  return StatusOf(http_.Call("POST", routes::TaskAction(task, "complete"), done.ToJson()));
}

Result<msg::UploadState> HttpCoordinator::UploadState(int64_t task, const std::string& name,
                                                      const std::string& attempt_id) {
  return Read<msg::UploadState>(http_.Call("GET", routes::UploadState(task, name, attempt_id)),
                                "upload state");
}

Status HttpCoordinator::Upload(const routes::ArtifactPut& put, const std::string& path) {
  return StatusOf(
      http_.Upload(routes::ArtifactUpload(put), path, static_cast<uint64_t>(put.offset)));
}

Result<msg::PartReceived> HttpCoordinator::UploadPart(const routes::ArtifactPut& put,
                                                      const std::string& path, uint64_t end) {
  return Read<msg::PartReceived>(
      http_.Upload(routes::ArtifactUpload(put), path, static_cast<uint64_t>(put.offset), end),
      "part reply");
}

Status HttpCoordinator::Download(int64_t task, const std::string& name, const std::string& path) {
  return http_.Download(routes::Artifact(task, name), path);
}

Result<msg::ArtifactInfo> HttpCoordinator::ArtifactInfo(int64_t task, const std::string& name) {
  return Read<msg::ArtifactInfo>(http_.Call("GET", routes::ArtifactInfo(task, name)),
                                 "artifact info");
}

Result<msg::Health> HttpCoordinator::Health() {
  return Read<msg::Health>(http_.Call("GET", routes::Health()), "health");
}

Result<msg::UiCode> HttpCoordinator::UiCode() {
  return Read<msg::UiCode>(http_.Call("POST", routes::UiCodes(), nlohmann::json::object()),
                           "the login code");
}

Result<msg::DatasetList> HttpCoordinator::Datasets(const routes::DatasetQuery& q) {
  return Read<msg::DatasetList>(http_.Call("GET", routes::Datasets(q)), "the datasets");
}

Result<msg::Submitted> HttpCoordinator::Submit(const nlohmann::json& submission) {
  return Read<msg::Submitted>(http_.Call("POST", routes::Batches(), submission),
                              "the submission's reply");
}

Result<msg::BatchList> HttpCoordinator::Batches(int64_t last,
                                                const std::optional<std::string>& label) {
  return Read<msg::BatchList>(http_.Call("GET", routes::BatchList(last, label)), "the batch list");
}

Result<msg::BatchStatus> HttpCoordinator::Batch(const std::string& id) {
  return Read<msg::BatchStatus>(http_.Call("GET", routes::Batch(id)), "the batch's status");
}

Result<msg::BatchResults> HttpCoordinator::Results(const std::string& id) {
  return Read<msg::BatchResults>(http_.Call("GET", routes::BatchResults(id)),
                                 "the batch's results");
}

Result<msg::BatchChanged> HttpCoordinator::ChangeBatch(const std::string& id,
                                                       const std::string& action,
                                                       const std::string& key) {
  auto reply = http_.Call("POST", routes::BatchAction(id, action), nlohmann::json::object());
  if (!reply.ok()) {
    return reply.status();
  }
  return msg::BatchChanged::FromJson(*reply, key, "the " + action + " reply");
}

Result<msg::ModelList> HttpCoordinator::Models(const routes::ModelQuery& q) {
  return Read<msg::ModelList>(http_.Call("GET", routes::Models(q)), "the models");
}

ApiFactory HttpApiFactory(Endpoint endpoint) {
  return [endpoint = std::move(endpoint)]() -> std::unique_ptr<CoordinatorApi> {
    return std::make_unique<HttpCoordinator>(endpoint);
  };
}

}  // namespace kickoff::client
