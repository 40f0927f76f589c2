// The reports of one batch as the dashboard shows them (GET
// /v1/batches/B/report, kickoffd's BatchReporter): the same commands as
// `kickoff report ...` and `kickoff results`, run inside kickoffd on its own
// Coordinator (no HTTP), each in text exactly as the command prints it and
// in its json format:
//
//   {"batch": B,
//    "outcomes": "...",           // as `kickoff watch` ends ("" before any match ended)
//    "pairings": [{"team", "opponent", "matches", "wins", "draws", "losses",
//                  "win_rate", "win_rate_low", "win_rate_high" (Wilson, 95%),
//                  "goal_difference": [per match], "mean_goal_difference"}],
//    "reports": [{"kind": "pairings"|"table3"|"sprt"|"null"|"table2",
//                 "command": "kickoff report table3 --batch B",
//                 "text": "...", "json": {...}}]}
//
// The per-pairing table always; Table 3 when the batch's spec has a report
// section; the sequential test's report when it has one; the null test's
// when it is one; Table 2 when it trained models. Runs on the caller's
// thread (kickoffd's I/O thread): a 10,000-match batch takes a few hundred
// milliseconds.
#ifndef KICKOFF_CLI_BATCH_REPORTS_H_
#define KICKOFF_CLI_BATCH_REPORTS_H_

#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/status.h"
#include "orchestrator/coordinator.h"

namespace kickoff::cli {

Result<nlohmann::json> BatchReports(orchestrator::Coordinator& coordinator, int64_t batch,
                                    int64_t now_ms);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_BATCH_REPORTS_H_
