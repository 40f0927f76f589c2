#include "orchestrator/report_source.h"

#include <map>
#include <optional>
#include <string>

#include "client/coordinator_api.h"
#include "core/messages.h"
#include "orchestrator/api_routes.h"
#include "reports/batch_reports.h"

namespace kickoff::orchestrator {
namespace {

using nlohmann::json;

// The read calls of the report commands, answered by a Coordinator in this
// process (each reply read with the same strict reader as over HTTP, the
// results taken as the message they are), and kept: the reports of one
// request read one batch's results once. The
// calls that change or lease are not a report's: they fail.
class CoordinatorReader : public client::CoordinatorApi {
 public:
  CoordinatorReader(Coordinator& c, int64_t now_ms) : c_(c), now_ms_(now_ms) {}

  Result<msg::BatchStatus> Batch(const std::string& id) override {
    if (auto it = batches_.find(id); it != batches_.end()) {
      return it->second;
    }
    KICKOFF_ASSIGN_OR_RETURN(int64_t b, Id(id));
    KICKOFF_ASSIGN_OR_RETURN(msg::BatchStatus s,
                             Read<msg::BatchStatus>(c_.ShowBatch(b, now_ms_), "the batch"));
    return batches_[id] = std::move(s);
  }
  Result<msg::BatchResults> Results(const std::string& id) override {
    if (auto it = results_.find(id); it != results_.end()) {
      return it->second;
    }
    KICKOFF_ASSIGN_OR_RETURN(int64_t b, Id(id));
    // Brief (no report reads validity, provenance, timings or artifacts),
    // and the message itself: 10,000 rows are not written and read again.
    KICKOFF_ASSIGN_OR_RETURN(msg::BatchResults r, c_.BriefResults(b));
    return results_[id] = std::move(r);
  }
  Result<msg::ModelList> Models(const client::routes::ModelQuery& q) override {
    std::vector<int64_t> batches;
    for (const std::string& id : q.batches) {
      KICKOFF_ASSIGN_OR_RETURN(int64_t b, Id(id));
      batches.push_back(b);
    }
    return Read<msg::ModelList>(c_.Models(q.team, batches, q.curves), "the models");
  }
  Result<msg::BatchList> Batches(int64_t last, const std::optional<std::string>& label) override {
    return Read<msg::BatchList>(c_.ListBatches(label, last, now_ms_), "the batch list");
  }
  Result<msg::DatasetList> Datasets(const client::routes::DatasetQuery&) override {
    return NotHere();
  }
  Result<msg::LeaseReply> Lease(const msg::LeaseRequest&) override { return NotHere(); }
  Result<msg::HeartbeatReply> Heartbeat(int64_t, const std::string&) override { return NotHere(); }
  Result<msg::WorkerHeartbeatReply> HeartbeatAll(const msg::WorkerHeartbeat&) override {
    return NotHere();
  }
  Status Release(int64_t, const std::string&) override { return NotHere(); }
  Status Complete(int64_t, const msg::Completion&) override { return NotHere(); }
  Result<msg::UploadState> UploadState(int64_t, const std::string&, const std::string&) override {
    return NotHere();
  }
  Status Upload(const client::routes::ArtifactPut&, const std::string&) override {
    return NotHere();
  }
  Result<msg::PartReceived> UploadPart(const client::routes::ArtifactPut&, const std::string&,
                                       uint64_t) override {
    return NotHere();
  }
  Status Download(int64_t, const std::string&, const std::string&) override { return NotHere(); }
  Result<msg::ArtifactInfo> ArtifactInfo(int64_t, const std::string&) override { return NotHere(); }
  Result<msg::Health> Health() override { return NotHere(); }
  Result<msg::UiCode> UiCode() override { return NotHere(); }
  Result<msg::Submitted> Submit(const json&) override { return NotHere(); }
  Result<msg::BatchChanged> ChangeBatch(const std::string&, const std::string&,
                                        const std::string&) override {
    return NotHere();
  }

 private:
  static Status NotHere() {
    return Status::FailedPrecondition("a batch's reports only read the coordinator");
  }
  static Result<int64_t> Id(const std::string& id) {
    const std::optional<int64_t> b = ToInt(id);
    if (!b) {
      return Status::NotFound("no batch " + id);
    }
    return *b;
  }
  template <typename T>
  static Result<T> Read(const Result<json>& j, std::string_view what) {
    if (!j.ok()) {
      return j.status();
    }
    return T::FromJson(*j, what);
  }

  Coordinator& c_;
  int64_t now_ms_;
  std::map<std::string, msg::BatchStatus> batches_;
  std::map<std::string, msg::BatchResults> results_;
};

}  // namespace

Result<json> ReportBatch(Coordinator& coordinator, int64_t batch, int64_t now_ms) {
  CoordinatorReader api(coordinator, now_ms);
  return reports::BatchReports(api, batch);
}

}  // namespace kickoff::orchestrator
