// `kickoff report table2 [--batch B ...] [--team NAME] [--format text|md|csv|json]`:
// the Table 2 layout of receiver-prediction accuracy. Rows are teams, columns
// the feature levels low, mid and high; each cell the test set's top-1 and
// top-2 with the number of samples. When a team and level were trained more
// than once (several batches), the newest model counts.
#ifndef KICKOFF_REPORTS_REPORT_COMMAND_H_
#define KICKOFF_REPORTS_REPORT_COMMAND_H_

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "analysis/comparison.h"
#include "client/coordinator_api.h"
#include "core/messages.h"
#include "core/status.h"
#include "reports/report_table.h"

namespace kickoff::reports {

// The report of a GET /v1/models answer.
Report Table2Report(const msg::ModelList& models);

int ReportTable2(client::CoordinatorApi& api, const std::vector<std::string>& batches,
                 const std::string& team, const std::string& format, std::ostream& out,
                 std::ostream& err);

// The match records of a GET /v1/batches/ID/results answer.
std::vector<analysis::MatchRecord> RecordsOf(const msg::BatchResults& results);

// `kickoff report table3 --batch B [--batch B2 ...] [--baseline TEAM --candidate TEAM]
//  [--format text|md|csv|json]`. Baseline and candidate default to the first
// batch's `report` section.
struct Table3Flags {
  std::vector<std::string> batches;
  std::string baseline, candidate;
  std::string format = "text";
};
Report Table3Report(const analysis::Table3& t, const std::string& title);
int ReportTable3(client::CoordinatorApi& api, const Table3Flags& flags, std::ostream& out,
                 std::ostream& err);

// `kickoff report compare --batch NEW --against OLD [--alpha 0.05]
//  [--format text|md|csv|json]`:
// every pairing of NEW's matchups (seen from the matchup's left team) that
// OLD played too. A regression is a drop in mean goal difference or win rate
// with p < alpha. Exit 0 when nothing regressed, 3 when something did, 2 on
// bad input (1 when the coordinator cannot be reached). When NEW has a
// sequential test, its decision sets the exit code instead, as
// `kickoff report sprt` does (0 H1, 3 H0, 4 no decision).
struct CompareRow {
  std::string team, opponent;
  analysis::TeamView old_view, new_view;
  analysis::ViewDifference difference;  // new against old
  bool regressed = false;
};
std::vector<CompareRow> ComparePairings(
    const std::vector<std::pair<std::string, std::string>>& pairings,
    const std::vector<analysis::MatchRecord>& old_records,
    const std::vector<analysis::MatchRecord>& new_records, double alpha);
Report CompareReport(const std::vector<CompareRow>& rows, const std::string& title, double alpha);
struct CompareFlags {
  std::string batch, against;
  double alpha = 0.05;
  std::string format = "text";
};
int ReportCompare(client::CoordinatorApi& api, const CompareFlags& flags, std::ostream& out,
                  std::ostream& err);

}  // namespace kickoff::reports

#endif  // KICKOFF_REPORTS_REPORT_COMMAND_H_
