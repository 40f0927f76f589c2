// Preflight: what can be checked of a batch on the machine that is about to
// run it (or, for `submit`, on the machine it is sent from), before a single
// match is queued. `kickoff validate` and `kickoff run` treat the problems as
// errors; `kickoff submit`, whose workers may be other hosts, as warnings
// unless --strict.
//
// FindServerProfile() also owns where a batch's named profile is looked for.
#ifndef KICKOFF_CLI_PREFLIGHT_H_
#define KICKOFF_CLI_PREFLIGHT_H_

#include <string>
#include <vector>

#include "core/batch_spec.h"
#include "core/server_spec.h"
#include "core/status.h"
#include "core/team_spec.h"

namespace kickoff::cli {

// The profile file of a batch: `flag` when given, else the batch's
// server.profile looked up as ../servers/NAME.json next to the batch file,
// then configs/servers/NAME.json under the current directory. NotFound
// "<batch>: /server/profile: no profile "NAME": looked for A, B" when none
// exists; InvalidArgument when the batch names none and no flag is given.
Result<std::string> FindServerProfile(const std::string& batch_path, const BatchSpec& spec,
                                      const std::string& flag);

// Every problem of running spec here, as "<file>: <pointer>: <message>":
// the server binary and each playing team's argv[0] not found or not
// executable (as the worker looks them up: next to the kickoff binaries, then
// PATH, relative ones from the working directory), a working directory that
// does not exist, an {env:NAME} that is unset here. Empty when all is well.
std::vector<std::string> PreflightProblems(const BatchSpec& spec, const TeamRegistry& teams,
                                           const ServerSpec& server,
                                           const std::string& server_source);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_PREFLIGHT_H_
