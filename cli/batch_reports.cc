#include "cli/batch_reports.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "analysis/comparison.h"
#include "cli/api_commands.h"
#include "cli/null_report.h"
#include "cli/report_command.h"
#include "cli/sprt_report.h"
#include "core/batch_spec.h"
#include "orchestrator/api_routes.h"

namespace kickoff::cli {
namespace {

using nlohmann::json;

// The read calls of the report commands, answered by a Coordinator in this
// process (each reply read with the same strict reader as over HTTP, the
// results taken as the message they are), and kept: the reports of one
// request read one batch's results once. The
// calls that change or lease are not a report's: they fail.
class CoordinatorReader : public client::CoordinatorApi {
 public:
  CoordinatorReader(orchestrator::Coordinator& c, int64_t now_ms) : c_(c), now_ms_(now_ms) {}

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
    const std::optional<int64_t> b = orchestrator::ToInt(id);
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

  orchestrator::Coordinator& c_;
  int64_t now_ms_;
  std::map<std::string, msg::BatchStatus> batches_;
  std::map<std::string, msg::BatchResults> results_;
};

// One report command in text and in json; nullopt when it has nothing to
// say of this batch (its exit code 2: no such section).
using Command = std::function<int(client::CoordinatorApi&, const std::string& format,
                                  std::ostream& out, std::ostream& err)>;
Result<std::optional<json>> RunReport(client::CoordinatorApi& api, const std::string& kind,
                                      const std::string& command_line, const Command& command) {
  std::ostringstream text, text_err, js, js_err;
  const int code = command(api, "text", text, text_err);
  if (code == 2 || code == 1) {
    if (code == 1) {
      return Status::Internal(command_line + ": " + text_err.str());
    }
    return std::optional<json>();
  }
  (void)command(api, "json", js, js_err);
  json parsed = json::parse(js.str(), nullptr, false);
  return std::optional<json>(json{{"kind", kind},
                                  {"command", command_line},
                                  {"text", text.str()},
                                  {"json", parsed.is_discarded() ? json() : parsed}});
}

// Per pairing, seen from the team that played left first (as the summary
// table does): what the plots draw, from analysis::ViewOf like every report.
json PairingViews(const msg::BatchResults& results) {
  const std::vector<analysis::MatchRecord> records = RecordsOf(results);
  std::vector<std::pair<std::string, std::string>> pairings;
  for (const msg::MatchRow& m : results.matches) {
    const auto same = [&](const auto& p) {
      return (p.first == m.left && p.second == m.right) ||
             (p.first == m.right && p.second == m.left);
    };
    if (std::find_if(pairings.begin(), pairings.end(), same) == pairings.end()) {
      pairings.emplace_back(m.left, m.right);
    }
  }
  json out = json::array();
  for (const auto& [team, opponent] : pairings) {
    const analysis::TeamView v = analysis::ViewOf(records, team, opponent);
    out.push_back({{"team", team},
                   {"opponent", opponent},
                   {"matches", v.valid},
                   {"wins", v.wins},
                   {"draws", v.draws},
                   {"losses", v.losses},
                   {"win_rate", v.win_rate},
                   {"win_rate_low", v.win_rate_ci.low},
                   {"win_rate_high", v.win_rate_ci.high},
                   {"goal_difference", v.goal_diff},
                   {"mean_goal_difference", v.goal_difference.mean}});
  }
  return out;
}

}  // namespace

Result<json> BatchReports(orchestrator::Coordinator& coordinator, int64_t batch, int64_t now_ms) {
  CoordinatorReader api(coordinator, now_ms);
  const std::string id = std::to_string(batch);
  KICKOFF_ASSIGN_OR_RETURN(msg::BatchStatus status, api.Batch(id));
  KICKOFF_ASSIGN_OR_RETURN(msg::BatchResults results, api.Results(id));
  json reports = json::array();
  reports.push_back({{"kind", "pairings"},
                     {"command", "per pairing, as kickoff run ends"},
                     {"text", SummaryTable(results)},
                     {"json", json()}});
  KICKOFF_ASSIGN_OR_RETURN(BatchSpec spec, ParseBatchSpec(status.spec, "the batch's spec"));
  const bool has_report = !spec.report.baseline.empty() && !spec.report.candidate.empty();
  std::vector<std::pair<std::string, Command>> commands;
  if (has_report) {
    commands.emplace_back("table3", [&](client::CoordinatorApi& a, const std::string& f,
                                        std::ostream& out, std::ostream& err) {
      Table3Flags flags;
      flags.batches = {id};
      flags.format = f;
      return ReportTable3(a, flags, out, err);
    });
  }
  if (status.sequential) {
    commands.emplace_back("sprt", [&](client::CoordinatorApi& a, const std::string& f,
                                      std::ostream& out, std::ostream& err) {
      const int code = ReportSprt(a, id, f, out, err);
      return code == 2 || code == 1 ? code : 0;  // a verdict (0, 3, 4) is not a failure
    });
  }
  if (spec.null_test) {
    commands.emplace_back("null", [&](client::CoordinatorApi& a, const std::string& f,
                                      std::ostream& out, std::ostream& err) {
      const int code = ReportNull(a, id, f, out, err);
      return code == 2 || code == 1 ? code : 0;  // a verdict (0, 4, 5) is not a failure
    });
  }
  if (status.train_tasks.done > 0) {
    commands.emplace_back(
        "table2", [&](client::CoordinatorApi& a, const std::string& f, std::ostream& out,
                      std::ostream& err) { return ReportTable2(a, {id}, "", f, out, err); });
  }
  for (const auto& [kind, command] : commands) {
    const std::string line = "kickoff report " + kind + " --batch " + id;
    KICKOFF_ASSIGN_OR_RETURN(
        std::optional<json> r,
        RunReport(api, kind,
                  kind == "sprt" || kind == "null" ? "kickoff report " + kind + " " + id : line,
                  command));
    if (r) {
      reports.push_back(std::move(*r));
    }
  }
  return json{{"batch", batch},
              {"outcomes", OutcomeSummary(results)},
              {"pairings", PairingViews(results)},
              {"reports", reports}};
}

}  // namespace kickoff::cli
