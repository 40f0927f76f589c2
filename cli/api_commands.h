// The CLI's coordinator commands: submit, status, watch, cancel, retry,
// results, datasets (the embedded `kickoff run` is run_command.h). Each returns the process exit
// code: 0 ok, 1 the work failed (a match did not complete, the coordinator
// said no), 2 bad input.
#ifndef KICKOFF_CLI_API_COMMANDS_H_
#define KICKOFF_CLI_API_COMMANDS_H_

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "client/coordinator_api.h"
#include "core/batch_spec.h"
#include "core/messages.h"
#include "core/status.h"
#include "reports/batch_views.h"

namespace kickoff::cli {

struct ConnectFlags {
  std::string url;         // --coordinator
  std::string token_file;  // --token-file
};

// Flags, then KICKOFF_URL / KICKOFF_TOKEN_FILE, then the local default
// (./kickoff-data/kickoffd.addr and ./kickoff-data/token, else 127.0.0.1:7700).
Result<client::Endpoint> ResolveEndpoint(const ConnectFlags& flags);

struct SubmitFlags {
  std::string spec;
  std::string teams;
  std::string server;  // "" = the batch's server.profile next to it
  std::string label;
  bool strict = false;  // submit: preflight problems are errors, not warnings
};

// Loads and checks the three files; the body of POST /v1/batches. With
// problems given, the preflight of cli/preflight.h runs and fills it; with
// parsed given, it gets the batch spec read.
Result<nlohmann::json> BuildSubmitBody(const SubmitFlags& flags,
                                       std::vector<std::string>* problems = nullptr,
                                       BatchSpec* parsed = nullptr);

int Submit(client::CoordinatorApi& api, const SubmitFlags& flags, bool wait, std::ostream& out,
           std::ostream& err);
// `kickoff batches [--label L] [--last K] [--format text|json|ids]`: newest
// first; K = 0 means all; `ids` prints one batch id a line (for scripts).
int Batches(client::CoordinatorApi& api, const std::string& label, int64_t last,
            const std::string& format, std::ostream& out, std::ostream& err);
int PrintStatus(client::CoordinatorApi& api, const std::string& batch, std::ostream& out,
                std::ostream& err);
// Polls until the batch ends; a live line on a terminal, plain lines otherwise.
// 0 when every match completed.
int Watch(client::CoordinatorApi& api, int64_t batch, std::ostream& out, std::ostream& err);
// `kickoff ui`: a one-time login address of the dashboard, on stdout alone
// (base_url: "http://HOST:PORT" as this command reaches kickoffd).
int Ui(client::CoordinatorApi& api, const std::string& base_url, std::ostream& out,
       std::ostream& err);
int Cancel(client::CoordinatorApi& api, const std::string& batch, std::ostream& out,
           std::ostream& err);
int Retry(client::CoordinatorApi& api, const std::string& batch, std::ostream& out,
          std::ostream& err);
// log_root: the data directory the logs are under, when it is read in place
// (--data): the log column then gives each file's path.
int Results(client::CoordinatorApi& api, const std::string& batch, const std::string& format,
            std::ostream& out, std::ostream& err, const std::string& log_root = "");

// `kickoff datasets [--team NAME] [--batch B] [--format text|md|csv|json]`:
// samples per team and level over the stored shards.
int Datasets(client::CoordinatorApi& api, const std::string& team, const std::string& batch,
             const std::string& format, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_API_COMMANDS_H_
