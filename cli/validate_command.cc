#include "cli/validate_command.h"

#include <map>
#include <optional>

#include "cli/preflight.h"
#include "core/batch_spec.h"
#include "core/printable.h"
#include "core/server_spec.h"
#include "core/team_spec.h"

namespace kickoff::cli {

int RunValidate(const ValidateOptions& opts, std::ostream& out, std::ostream& err) {
  bool all_ok = true;
  auto report = [&](const std::string& message) {
    err << PrintableLines(message) << "\n";  // may quote a spec's values
    all_ok = false;
  };

  std::optional<TeamRegistry> teams;
  if (!opts.teams.empty()) {
    Result<TeamRegistry> r = TeamRegistry::Load(opts.teams);
    if (r.ok()) {
      teams = std::move(r).value();
    } else {
      report(r.status().message());
    }
  }
  std::map<std::string, Result<ServerSpec>> profiles;  // by path, each read once
  for (const std::string& path : opts.batches) {
    Result<BatchSpec> spec = LoadBatchSpec(path);
    if (!spec.ok()) {
      report(spec.status().message());
      continue;
    }
    bool ok = true;
    if (teams) {
      if (Status v = ValidateBatch(*spec, path, *teams); !v.ok()) {
        report(v.message());
        ok = false;
      }
    }
    std::optional<ServerSpec> server;
    std::string server_path;
    if (!spec->server_profile.empty() || !opts.server.empty()) {
      Result<std::string> found = FindServerProfile(path, *spec, opts.server);
      if (!found.ok()) {
        report(found.status().message());
        ok = false;
      } else {
        server_path = *found;
        auto it = profiles.try_emplace(server_path, LoadServerSpec(server_path)).first;
        if (!it->second.ok()) {
          report(it->second.status().message());
          ok = false;
        } else {
          server = *it->second;
        }
      }
    }
    if (ok && teams && server && opts.local_checks) {
      for (const std::string& problem : PreflightProblems(*spec, *teams, *server, server_path)) {
        report(problem);
        ok = false;
      }
    }
    if (ok) {
      out << "ok: " << path << ": " << spec->MatchCount() << " matches";
      if (spec->sequential) {
        out << " at most (a " << Name(spec->sequential->test)
            << " sequential test stops them once it decides)";
      }
      out << "\n";
    }
  }
  return all_ok ? 0 : 2;
}

}  // namespace kickoff::cli
