#include "reports/batch_reports.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "analysis/comparison.h"
#include "core/batch_spec.h"
#include "reports/batch_views.h"
#include "reports/null_report.h"
#include "reports/report_command.h"
#include "reports/sprt_report.h"

namespace kickoff::reports {
namespace {

using nlohmann::json;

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

Result<json> BatchReports(client::CoordinatorApi& api, int64_t batch) {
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

}  // namespace kickoff::reports
