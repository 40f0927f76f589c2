// The views of a batch that the commands print and the reports build on:
// the progress line, the outcome summary, the results and datasets in their
// formats (reports/report_table.h), the summary per pairing.
#ifndef KICKOFF_REPORTS_BATCH_VIEWS_H_
#define KICKOFF_REPORTS_BATCH_VIEWS_H_

#include <string>

#include "core/messages.h"
#include "reports/report_table.h"

namespace kickoff::reports {

// Per pairing, the first team's view folded over both sides
// (analysis::ViewOf): matches, mean score for-against, wins/draws/losses
// (completed matches only). Text.
std::string SummaryTable(const msg::BatchResults& results);

// `kickoff datasets`: samples per team and level over the stored shards.
Report DatasetsReport(const msg::DatasetList& datasets);
// The end of `watch` and `run`: the count per outcome ("outcomes: 3 completed,
// 1 invalid"), then per outcome the first line of each distinct reason with
// the number of matches that gave it. "" when no match has ended.
std::string OutcomeSummary(const msg::BatchResults& results);
// One row per match; text and md have a short reason column, csv the
// reason's first line, json each row whole (with its provenance).
Report ResultsReport(const msg::BatchResults& results, const std::string& log_root = "");
// The one-line progress of `status` and `watch` from GET /v1/batches/ID:
// done/planned, failures, running, matches not needed, rate, ETA, matches
// waiting for training or never played, follow-up tasks; and a sequential
// test's LLR in its bounds, units and estimate (its verdict once decided).
std::string ProgressLine(const msg::BatchStatus& batch);
// A sequential test in a line: "H1 accepted after 212 of 1000 matches (LLR
// 2.97 >= 2.94)" once decided, else the LLR in its bounds, the units and the
// estimate so far ("inconclusive: ..." when the batch ended without one).
std::string SequentialLine(const msg::SequentialView& test);

}  // namespace kickoff::reports

#endif  // KICKOFF_REPORTS_BATCH_VIEWS_H_
