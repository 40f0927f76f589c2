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
//         "env": {"LD_LIBRARY_PATH": "{env:KICKOFF_RCSS_PREFIX}/lib"},
//                                                 // optional: added to the worker's environment
//         "model_argv": ["--model", "{model}"]    // optional: appended to argv when a batch
//                                                 //   gives the team a model ({model}: its file)
//       }
//     ]
//   }
// argv, working_dir and env values take the placeholders of core/placeholders.h
// ({host} {port} {coach_port} {olcoach_port} {team_name} {seed} {run_dir} {side}
// {env:NAME}); model_argv also {model}. Any other {word} is an error. A relative
// working_dir is resolved against the registry's directory unless it starts with a
// placeholder. A program name without '/' is looked up next to the kickoff binaries,
// then on PATH. argv is executed directly, never through a shell.
#ifndef KICKOFF_CORE_TEAM_SPEC_H_
#define KICKOFF_CORE_TEAM_SPEC_H_

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/placeholders.h"
#include "core/server_spec.h"
#include "core/status.h"
#include "core/strict_json.h"

namespace kickoff {

struct TeamSpec {
  std::string name;
  std::string team_name;
  std::vector<std::string> argv;
  std::vector<std::string> model_argv;  // appended when the team plays with a model
  std::string
      working_dir;  // absolute (or starting with a placeholder), or "" for the run directory
  bool synch_mode = true;
  bool detaches = false;
  ServerOptions server_options;
  Environment env;  // added to the worker's environment for the team's processes

  nlohmann::json ToJson() const;
};

// Reads one registry entry at pointer, reporting to diag; a relative
// working_dir is resolved against base_dir. Names are not checked for
// duplicates (that is the registry's).
TeamSpec ReadTeamSpec(const nlohmann::json& entry, const std::string& pointer,
                      const std::string& base_dir, Diagnostics& diag);

// What makes a team the program it is: its registry entry without its two
// names (argv, model_argv, working_dir, synch_mode, detaches,
// server_options, env, as ToJson() writes them). Two entries that differ
// only in name and team_name run the same program; the two teams of a null
// test (core/batch_spec.h, "null_test") must.
nlohmann::json ProgramOf(const TeamSpec& team);
// The keys of ProgramOf in which a and b differ, comma-separated ("" when
// they run the same program).
std::string ProgramDifference(const TeamSpec& a, const TeamSpec& b);
// SHA-256 (hex) of ProgramOf(team) as JSON text: equal for the same program,
// whatever the team is called (BatchStatus's setup carries it).
std::string ProgramDigest(const TeamSpec& team);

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
