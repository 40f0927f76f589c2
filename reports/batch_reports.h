// The reports of one batch as the dashboard shows them (GET
// /v1/batches/B/report, kickoffd's BatchReporter): the same commands as
// `kickoff report ...` and `kickoff results`, run on the API they are given
// (in kickoffd, its own Coordinator without HTTP: orchestrator/
// report_source.h), each in text exactly as the command prints it and in its
// json format:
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
// thread (in kickoffd, a reader thread: HttpServer::SetReader): a
// 10,000-match batch takes a few hundred milliseconds.
#ifndef KICKOFF_REPORTS_BATCH_REPORTS_H_
#define KICKOFF_REPORTS_BATCH_REPORTS_H_

#include <cstdint>
#include <nlohmann/json.hpp>

#include "client/coordinator_api.h"
#include "core/status.h"

namespace kickoff::reports {

// Only api's reads are called (Batch, Results, Models, Batches).
Result<nlohmann::json> BatchReports(client::CoordinatorApi& api, int64_t batch);

}  // namespace kickoff::reports

#endif  // KICKOFF_REPORTS_BATCH_REPORTS_H_
