// The targets of kickoffd's API, built in one place: every route the CLI,
// the worker and the benchmarks call (the server's side is
// orchestrator/http_server.cc). Values from users are %-encoded; ids of
// batches are passed as the user wrote them (kickoffd answers 404 for one
// that is not a number).
//
//   GET  /v1/health                           GET  /metrics
//   POST /v1/batches                          GET  /v1/batches?last=N&label=L
//   GET  /v1/batches/B                        POST /v1/batches/B/{cancel,retry}
//   GET  /v1/batches/B/results[?brief=1]      GET  /v1/batches/B/report (the dashboard's)
//   GET  /v1/tasks/T/match (one match's row)
//   GET  /v1/datasets?team=T&batch=B&shards=1 GET  /v1/models?team=T&batch=B1,B2&curves=1
//   POST /v1/lease                            POST /v1/tasks/T/{heartbeat,release,complete}
//   POST /v1/heartbeat (every lease of a worker)
//   GET  /v1/tasks/T/uploads/NAME?attempt_id=A
//   PUT  /v1/tasks/T/artifacts/NAME?attempt_id=A&size=S&sha256=H[&offset=N][&partial=1]
//   GET  /v1/tasks/T/artifacts/NAME
//   POST /v1/ui/codes                         GET  /ui/login?code=C (the dashboard)
#ifndef KICKOFF_CLIENT_ROUTES_H_
#define KICKOFF_CLIENT_ROUTES_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace kickoff::client::routes {

std::string Health();
std::string Metrics();
// POST: a one-time code for the dashboard; the page that redeems it.
std::string UiCodes();
std::string UiLogin(std::string_view code);

// POST: a submission.
std::string Batches();
// GET: the newest `last` batches (0: all), with the label when given.
std::string BatchList(int64_t last, const std::optional<std::string>& label);
std::string Batch(std::string_view id);
// POST "cancel" or "retry".
std::string BatchAction(std::string_view id, std::string_view action);
std::string BatchResults(std::string_view id);

struct DatasetQuery {
  std::optional<std::string> team;
  std::optional<std::string> batch;
  bool shards = false;
};
std::string Datasets(const DatasetQuery& q);

struct ModelQuery {
  std::optional<std::string> team;
  std::vector<std::string> batches;
  bool curves = false;
};
std::string Models(const ModelQuery& q);

std::string Lease();
// POST: a worker's every lease at once.
std::string Heartbeat();
// POST "heartbeat", "release" or "complete".
std::string TaskAction(int64_t task, std::string_view action);
std::string UploadState(int64_t task, std::string_view name, std::string_view attempt_id);

// GET: the stored artifact.
std::string Artifact(int64_t task, std::string_view name);
// GET: where it is (msg::ArtifactInfo).
std::string ArtifactInfo(int64_t task, std::string_view name);
// PUT: an artifact of an attempt; size and sha256 are the whole file's.
struct ArtifactPut {
  ArtifactPut() = default;
  ArtifactPut(int64_t task_id, std::string artifact, std::string attempt,
              std::optional<int64_t> whole_size = std::nullopt,
              std::optional<std::string> whole_sha256 = std::nullopt, int64_t from = 0)
      : task(task_id),
        name(std::move(artifact)),
        attempt_id(std::move(attempt)),
        size(whole_size),
        sha256(std::move(whole_sha256)),
        offset(from) {}

  int64_t task = 0;
  std::string name;
  std::string attempt_id;
  std::optional<int64_t> size;  // with sha256: a final upload
  std::optional<std::string> sha256;
  int64_t offset = 0;    // where the body starts in the file
  bool partial = false;  // a part of a file still being written
};
std::string ArtifactUpload(const ArtifactPut& put);

}  // namespace kickoff::client::routes

#endif  // KICKOFF_CLIENT_ROUTES_H_
