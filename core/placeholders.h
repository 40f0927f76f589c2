// Placeholders in the strings of team entries and server profiles, and the
// `env` objects both take.
//
// A placeholder is `{name}`. The per-match ones are filled by the worker when
// it starts a process: {host} {port} {coach_port} {olcoach_port} {team_name}
// {seed} {run_dir} {side}, and {model} in a team's model_argv. `{env:NAME}`
// is the value of the environment variable NAME on the worker that runs the
// match (so one registry serves hosts whose teams live in different places,
// e.g. "{env:KICKOFF_RCSS_PREFIX}/teams/helios-base"); a NAME that is unset
// there fails the match as spawn_failed, naming the variable.
//
// Where each kind is allowed:
//   team argv, working_dir, env values   every per-match one, {env:NAME}
//   team model_argv                       the same and {model}
//   server binary, server env values      {run_dir}, {env:NAME}
// Any other `{word}`, and an unmatched brace, is an error at parse time.
#ifndef KICKOFF_CORE_PLACEHOLDERS_H_
#define KICKOFF_CORE_PLACEHOLDERS_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/strict_json.h"

namespace kickoff {

// Which placeholders a string may use (see the table above).
enum class PlaceholderSet { kServer, kTeam, kModel };

// Values for the placeholders of one process.
struct ArgvValues {
  std::string host;
  int port = 0;
  int coach_port = 0;
  int olcoach_port = 0;
  std::string team_name;
  uint64_t seed = 0;
  std::string run_dir;
  std::string side;   // "l" or "r"
  std::string model;  // the model file, for model_argv
};

// The per-match placeholder names of team argv, without braces.
const std::vector<std::string>& ArgvPlaceholders();

// "{host}, {port}, ..." and "{env:NAME}": the names a set admits, for messages.
std::string KnownPlaceholders(PlaceholderSet set);

// The first unknown or malformed placeholder in arg ("{foo}", "{" for an
// unclosed brace, "}" for a stray one), or nullopt when arg is fine.
std::optional<std::string> FindBadPlaceholder(const std::string& arg,
                                              PlaceholderSet set = PlaceholderSet::kTeam);

// The names of the {env:NAME} placeholders in arg, in order.
std::vector<std::string> EnvPlaceholders(const std::string& arg);

// Substitutes every placeholder of arg, which must have passed
// FindBadPlaceholder; {env:NAME} is read from this process's environment.
// NotFound "environment variable NAME is not set" when one is unset.
Result<std::string> ExpandPlaceholders(const std::string& arg, const ArgvValues& v);
Result<std::vector<std::string>> ExpandArgv(const std::vector<std::string>& argv,
                                            const ArgvValues& v);

// Name -> value of the variables a process gets on top of the worker's.
using Environment = std::map<std::string, std::string>;

// Reads an `env` object at pointer: names [A-Za-z_][A-Za-z0-9_]*, string
// values whose placeholders belong to set; RCSS_CONF_DIR is the worker's.
void ReadEnvironment(const nlohmann::json& value, const std::string& pointer, PlaceholderSet set,
                     Diagnostics& diag, Environment* out);

// Each value of env expanded.
Result<Environment> ExpandEnvironment(const Environment& env, const ArgvValues& v);

}  // namespace kickoff

#endif  // KICKOFF_CORE_PLACEHOLDERS_H_
