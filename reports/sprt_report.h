// `kickoff report sprt BATCH [--format text|md|csv|json]`: a batch's
// sequential test (the "sequential" section of its spec) as it stands: the
// design (hypotheses, error rates, model), the LLR against its bounds, the
// units and matches it counted against the planned ones, W-D-L and the
// pentanomial (or trinomial) counts, Elo and normalised Elo with 95%
// intervals (head to head) or the change in goal difference (common
// opponents), the decision and the matches it saved, and the last null test
// of the same setup (reports/null_report.h, LastNullTest: for the candidate's
// or the baseline's program) with its verdict, or that there is none.
//
// Exit codes say what the test found: 0 H1 accepted (passed), 3 H0 accepted
// (failed: with bounds such as [-3, 1], a regression), 4 no decision (the
// batch stopped at its maximum, or still runs), 2 when the batch has no
// sequential test, 1 when the coordinator cannot be reached.
#ifndef KICKOFF_REPORTS_SPRT_REPORT_H_
#define KICKOFF_REPORTS_SPRT_REPORT_H_

#include <ostream>
#include <string>

#include "client/coordinator_api.h"
#include "core/messages.h"
#include "reports/report_table.h"

namespace kickoff::reports {

inline constexpr int kExitH0 = 3;
inline constexpr int kExitNoDecision = 4;

// The exit code of a test's verdict (above).
int ExitCodeOfVerdict(const msg::SequentialView& test);

// The report of a batch's test (`batch.sequential` must be set).
Report SprtReport(const msg::BatchStatus& batch);

int ReportSprt(client::CoordinatorApi& api, const std::string& batch, const std::string& format,
               std::ostream& out, std::ostream& err);

}  // namespace kickoff::reports

#endif  // KICKOFF_REPORTS_SPRT_REPORT_H_
