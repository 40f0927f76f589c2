// The reports of a batch (reports/batch_reports.h) read from a Coordinator
// in this process, without HTTP: the BatchReporter that kickoffd and the
// embedded `kickoff run` hand to their HTTP server (api_routes.h).
#ifndef KICKOFF_ORCHESTRATOR_REPORT_SOURCE_H_
#define KICKOFF_ORCHESTRATOR_REPORT_SOURCE_H_

#include <cstdint>
#include <nlohmann/json.hpp>

#include "core/status.h"
#include "orchestrator/coordinator.h"

namespace kickoff::orchestrator {

// reports::BatchReports over `coordinator`: its reads answered by the
// coordinator as at now_ms, each batch and its results read once.
Result<nlohmann::json> ReportBatch(Coordinator& coordinator, int64_t batch, int64_t now_ms);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_REPORT_SOURCE_H_
