// `kickoff report null BATCH [--format text|md|csv|json]`: a null test (a
// batch whose spec says "null_test": true, core/batch_spec.h: each team
// against itself under another name, in pairs with the sides swapped), per
// matchup and, with several, over all: the complete pairs and their
// matches, the first-listed team's W-D-L, its share of the points and the
// left side's with 99% intervals, its Elo with a 95% interval and the
// correlation of its two results within a pair (analysis/null_test.h).
// The verdict is on all pairs together: "no bias at the 99% level", or which
// share's interval leaves out one half.
//
// Exit codes: 0 no bias at the 99% level, 5 biased, 4 no verdict (fewer
// than analysis::kNullTestMinPairs complete pairs, or the batch still
// runs), 2 when the batch is not a null test (or there is no such batch),
// 1 when the coordinator cannot be reached.
//
// `kickoff report sprt` names the last null test of the same setup
// (LastNullTest below).
#ifndef KICKOFF_REPORTS_NULL_REPORT_H_
#define KICKOFF_REPORTS_NULL_REPORT_H_

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "analysis/null_test.h"
#include "client/coordinator_api.h"
#include "core/batch_spec.h"
#include "core/messages.h"
#include "reports/report_table.h"

namespace kickoff::reports {

inline constexpr int kExitBiased = 5;
inline constexpr int kExitNoVerdict = 4;

struct NullTestMatchup {
  std::string first, second;  // as listed in the matchup
  analysis::NullTestFigures figures;
};

// A null test's figures from its spec and results: match i is the spec's
// ExpandBatch()[i]; a pair counts when both its matches completed.
struct NullTestResult {
  std::vector<NullTestMatchup> matchups;
  analysis::NullTestFigures all;  // every matchup's pairs together
  int64_t left_out = 0;           // played matches not in a complete pair
};
NullTestResult NullTestOfBatch(const BatchSpec& spec, const msg::BatchResults& results);

// "no bias at the 99% level", "biased at the 99% level: ...", or why there
// is no verdict; the figures follow in brackets.
std::string NullVerdictLine(const msg::BatchStatus& batch, const NullTestResult& r);
int ExitCodeOfNullTest(const msg::BatchStatus& batch, const NullTestResult& r);

Report NullReport(const msg::BatchStatus& batch, const NullTestResult& r);

int ReportNull(client::CoordinatorApi& api, const std::string& batch, const std::string& format,
               std::ostream& out, std::ostream& err);

// The last finished null test of a batch's setup. The same setup: a null
// test with the same server (BatchSetup's server_digest: the profile's
// binary, options, env and pin_cpus as stored with each batch) in which a
// team runs the program (ProgramDigest) of one of `teams` (for report sprt:
// the candidate, then the baseline); failing that, the last one with the
// same server only. Last: the latest finished_at. (A batch's own server
// options, such as a shorter half, are not part of its setup.)
struct SetupTeam {
  std::string role;  // "candidate", "baseline"
  std::string team;
};
struct NullTestMention {
  msg::BatchStatus batch;
  std::string criterion;  // what matched, in words
  NullTestResult result;
};
Result<std::optional<NullTestMention>> LastNullTest(client::CoordinatorApi& api,
                                                    const msg::BatchStatus& of,
                                                    const std::vector<SetupTeam>& teams);
// One line for a report: the null test found, or that none was.
std::string NullTestMentionLine(const msg::BatchStatus& of,
                                const std::optional<NullTestMention>& found);
nlohmann::json NullTestMentionJson(const std::optional<NullTestMention>& found);

}  // namespace kickoff::reports

#endif  // KICKOFF_REPORTS_NULL_REPORT_H_
