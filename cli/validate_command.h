// `kickoff validate FILE... [--teams FILE] [--server FILE] [--syntax-only]`.
#ifndef KICKOFF_CLI_VALIDATE_COMMAND_H_
#define KICKOFF_CLI_VALIDATE_COMMAND_H_

#include <ostream>
#include <string>
#include <vector>

namespace kickoff::cli {

struct ValidateOptions {
  std::vector<std::string> batches;
  std::string teams;   // "" = check team names only by their syntax
  std::string server;  // "" = each batch's server.profile, looked up (cli/preflight.h)
  // With a registry: also check that the server and the teams can be started
  // here (cli/preflight.h); --syntax-only turns it off (batches for other hosts).
  bool local_checks = true;
};

// Prints "ok: FILE: N matches" per valid batch on out and every error on err:
// syntax, team names against the registry, the server profile found and
// valid, and the local checks. Returns 0 when every file is valid, 2 otherwise.
int RunValidate(const ValidateOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_VALIDATE_COMMAND_H_
