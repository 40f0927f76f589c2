// `kickoff validate FILE... [--teams FILE] [--server FILE]`.
#ifndef KICKOFF_CLI_VALIDATE_COMMAND_H_
#define KICKOFF_CLI_VALIDATE_COMMAND_H_

#include <ostream>
#include <string>
#include <vector>

namespace kickoff::cli {

struct ValidateOptions {
  std::vector<std::string> batches;
  std::string teams;   // "" = check team names only by their syntax
  std::string server;  // "" = no profile to check
};

// Prints "ok: FILE: N matches" per valid batch on out and every error on err.
// Returns 0 when every file is valid, 2 otherwise.
int RunValidate(const ValidateOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_VALIDATE_COMMAND_H_
