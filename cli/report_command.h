// `kickoff report table2 [--batch B ...] [--team NAME] [--format text|md|csv|json]`:
// the Table 2 layout of receiver-prediction accuracy. Rows are teams, columns
// the feature levels low, mid and high; each cell the test set's top-1 and
// top-2 with the number of samples. When a team and level were trained more
// than once (several batches), the newest model counts.
#ifndef KICKOFF_CLI_REPORT_COMMAND_H_
#define KICKOFF_CLI_REPORT_COMMAND_H_

#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "client/api_client.h"
#include "core/status.h"

namespace kickoff::cli {

// Renders a GET /v1/models answer.
Result<std::string> FormatTable2(const nlohmann::json& models, const std::string& format);

int ReportTable2(client::ApiClient& api, const std::vector<std::string>& batches, const std::string& team,
                 const std::string& format, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_REPORT_COMMAND_H_
