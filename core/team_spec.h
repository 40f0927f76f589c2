// TeamRegistry: how to start each team (configs/teams/*.json).
//
// File format:
//   {
//     "description": "...",                       // optional
//     "teams": [
//       {
//         "name": "Helios2017",                   // the name batches use, [A-Za-z0-9_.-]{1,64}
//         "team_name": "HELIOS2017",              // sent to rcssserver: 1-15 of [A-Za-z0-9_-]
//         "argv": ["./start.sh", "-h", "{host}", "-p", "{port}", "-t", "{team_name}"],
//         "working_dir": "/opt/teams/helios2017", // optional; relative to the registry file
//         "synch_mode": true,                     // optional (true): answers (think) with (done)
//         "detaches": false,                      // optional (false): the start command exits at
//                                                 //   once and leaves its players running
//         "server_options": {},                   // optional: options this team needs
//         "model_argv": ["--model", "{model}"]    // optional: appended to argv when a batch
//                                                 //   gives the team a model ({model}: its file)
//       }
//     ]
//   }
// argv placeholders: {host} {port} {coach_port} {olcoach_port} {team_name}
// {seed} {run_dir} {side}; model_argv also {model}. Any other {word} is an error. A program name
// without '/' is looked up next to the kickoff binaries, then on PATH. argv is
// executed directly, never through a shell.
#ifndef KICKOFF_CORE_TEAM_SPEC_H_
#define KICKOFF_CORE_TEAM_SPEC_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/server_spec.h"
#include "core/status.h"

namespace kickoff {

struct TeamSpec {
  std::string name;
  std::string team_name;
  std::vector<std::string> argv;
  std::vector<std::string> model_argv;  // appended when the team plays with a model
  std::string working_dir;  // absolute, or "" for the match's run directory
  bool synch_mode = true;
  bool detaches = false;
  ServerOptions server_options;

  nlohmann::json ToJson() const;
};

// Values for the argv placeholders of one process.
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

// The placeholder names argv may use, without braces.
const std::vector<std::string>& ArgvPlaceholders();

// Returns the name of the first unknown or malformed placeholder in arg
// ("{foo}", or "{" for an unclosed brace), or nullopt when arg is fine.
// allow_model admits {model} (model_argv only).
std::optional<std::string> FindBadPlaceholder(const std::string& arg, bool allow_model = false);

// Substitutes every placeholder. argv must have passed validation.
std::vector<std::string> ExpandArgv(const std::vector<std::string>& argv, const ArgvValues& v);

class TeamRegistry {
 public:
  const TeamSpec* Find(const std::string& name) const;
  const std::vector<TeamSpec>& teams() const { return teams_; }
  const std::string& source() const { return source_; }

  nlohmann::json ToJson() const;

  // Parses a registry; relative working_dirs are resolved against base_dir.
  static Result<TeamRegistry> Parse(const nlohmann::json& doc, const std::string& source,
                                    const std::string& base_dir);
  // Loads a file; base_dir is the file's directory.
  static Result<TeamRegistry> Load(const std::string& path);

 private:
  std::string source_;
  std::vector<TeamSpec> teams_;
};

}  // namespace kickoff

#endif  // KICKOFF_CORE_TEAM_SPEC_H_
