#include "cli/validate_command.h"

#include <optional>

#include "core/batch_spec.h"
#include "core/server_spec.h"
#include "core/team_spec.h"

namespace kickoff::cli {

int RunValidate(const ValidateOptions& opts, std::ostream& out, std::ostream& err) {
  bool all_ok = true;
  auto report = [&](const Status& s) {
    err << s.message() << "\n";
    all_ok = false;
  };

  std::optional<TeamRegistry> teams;
  if (!opts.teams.empty()) {
    Result<TeamRegistry> r = TeamRegistry::Load(opts.teams);
    if (r.ok()) {
      teams = std::move(r).value();
    } else {
      report(r.status());
    }
  }
  if (!opts.server.empty()) {
    Result<ServerSpec> s = LoadServerSpec(opts.server);
    if (!s.ok()) {
      report(s.status());
    }
  }

  for (const std::string& path : opts.batches) {
    Result<BatchSpec> spec = LoadBatchSpec(path);
    if (!spec.ok()) {
      report(spec.status());
      continue;
    }
    if (teams) {
      Status v = ValidateBatch(*spec, path, *teams);
      if (!v.ok()) {
        report(v);
        continue;
      }
    }
    out << "ok: " << path << ": " << spec->MatchCount() << " matches\n";
  }
  return all_ok ? 0 : 2;
}

}  // namespace kickoff::cli
