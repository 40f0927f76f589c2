// ServerSpec: a server profile (configs/servers/*.json), which simulator
// binary to run and its base options, plus the option map type shared by
// profiles, team entries and batch overrides.
//
// File format:
//   {
//     "name": "rcssserver",                 // [A-Za-z0-9_.-]{1,64}
//     "description": "...",                 // optional
//     "binary": "rcssserver",               // path, or a name looked up on PATH
//     "options": {"server::auto_mode": true, ...},  // optional
//     "env": {"LD_LIBRARY_PATH": "{env:KICKOFF_RCSS_PREFIX}/lib"},  // optional
//     "pin_cpus": false                     // optional, default true
//   }
// pin_cpus false: a worker that binds each slot's matches to its share of
// the CPUs (the default, kickoff-worker --no-pin-cpus turns it off) leaves
// this server's matches unbound; the README's real.batch figures say when.
// binary and env values take {run_dir} and {env:NAME} (core/placeholders.h);
// env is added to the worker's environment for the server process.
// Option names are "namespace::name" (server::, player::, CSVSaver:: for
// rcssserver; minisim:: is minisim's own); values are booleans, numbers or
// strings. The options a worker sets for every match (ports, log directories,
// CSV file, team start commands, player::random_seed) may not be set here.
#ifndef KICKOFF_CORE_SERVER_SPEC_H_
#define KICKOFF_CORE_SERVER_SPEC_H_

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/placeholders.h"
#include "core/status.h"
#include "core/strict_json.h"

namespace kickoff {

// Option name -> scalar JSON value, in name order.
using ServerOptions = std::map<std::string, nlohmann::json>;

// Reads an options object at pointer into *out, reporting bad names, non-scalar
// values and options the worker owns.
void ReadServerOptions(const nlohmann::json& value, const std::string& pointer, Diagnostics& diag,
                       ServerOptions* out);

// "server::port=7000"; strings are single-quoted so that rcssserver never reads
// them as numbers or booleans (rcssserver-reference.md §1.1).
std::string FormatServerArg(const std::string& name, const nlohmann::json& value);

// True when value is true, 1, "true" or "on" (rcssserver's boolean forms).
bool OptionIsTrue(const nlohmann::json& value);

struct ServerSpec {
  std::string name;
  std::string description;
  std::string binary;
  ServerOptions options;
  Environment env;
  bool pin_cpus = true;

  nlohmann::json ToJson() const;
};

// SHA-256 (hex) of the profile without its name and description (binary,
// options, env, pin_cpus): equal for profiles that start the same server.
std::string ServerDigest(const ServerSpec& spec);

// Reads a profile at pointer, reporting to diag.
ServerSpec ReadServerSpec(const nlohmann::json& doc, const std::string& pointer, Diagnostics& diag);
// Parses a profile; errors are "<source>: <pointer>: <message>" lines.
Result<ServerSpec> ParseServerSpec(const nlohmann::json& doc, const std::string& source);
Result<ServerSpec> LoadServerSpec(const std::string& path);

}  // namespace kickoff

#endif  // KICKOFF_CORE_SERVER_SPEC_H_
