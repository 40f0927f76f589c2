#include "cli/extract_command.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "analysis/dataset_writer.h"

namespace kickoff::cli {

Result<std::vector<FeatureLevel>> ParseLevels(const std::string& level) {
  if (level == "all") {
    return std::vector<FeatureLevel>{FeatureLevel::kLow, FeatureLevel::kMid, FeatureLevel::kHigh};
  }
  if (auto l = ParseFeatureLevel(level)) {
    return std::vector<FeatureLevel>{*l};
  }
  return Status::InvalidArgument("--level: \"" + level + "\" is not one of low, mid, high, all");
}

std::string ShardLogId(const std::string& log_path) {
  namespace fs = std::filesystem;
  const fs::path p = fs::path(log_path).lexically_normal();
  const std::string task = p.parent_path().filename().string();
  const bool stored =
      (p.filename() == "game.rcg.gz" || p.filename() == "game.rcg") && !task.empty() &&
      std::all_of(task.begin(), task.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
      p.parent_path().parent_path().filename() == "artifacts";
  return stored ? "task" + task : analysis::LogId(log_path);
}

int RunExtract(const ExtractFlags& flags, std::ostream& out, std::ostream& err) {
  Result<std::vector<FeatureLevel>> levels = ParseLevels(flags.level);
  if (!levels.ok()) {
    err << "kickoff extract: " << levels.status().message() << "\n";
    return 2;
  }
  analysis::ExtractOptions o;
  o.teams = flags.teams;
  o.levels = *levels;
  o.out_dir = flags.out;
  o.gzip = flags.gzip;
  o.strict = flags.strict;
  int rc = 0;
  std::map<std::string, int64_t> total;
  int64_t logs_ok = 0;
  std::map<std::string, std::string> log_of_id;  // each id's first log
  for (const std::string& log : flags.logs) {
    o.log_id = ShardLogId(log);
    o.force = flags.force;
    if (auto [it, fresh] = log_of_id.emplace(o.log_id, log); !fresh) {
      err << "kickoff extract: " << log << ": its shards would be named " << o.log_id
          << ", as those of " << it->second << ": not extracted (rename one of them)\n";
      rc = rc == 1 ? 1 : 2;
      continue;
    }
    Result<analysis::ExtractResult> r = analysis::ExtractLog(log, o);
    if (!r.ok()) {
      err << "kickoff extract: " << r.status().message() << "\n";
      const bool io = r.status().code() == StatusCode::kIoError ||
                      r.status().code() == StatusCode::kResourceExhausted;
      rc = io ? 1 : (rc == 1 ? 1 : 2);
      continue;
    }
    ++logs_ok;
    out << log << ":";
    std::string last_team;
    for (const auto& s : r->shards) {
      if (s.team != last_team) {
        out << (last_team.empty() ? " " : ", ") << s.team << " " << s.samples << " samples";
        total[s.team] += s.samples;
        last_team = s.team;
      }
    }
    const auto& st = r->stats;
    out << " (" << st.shows << " shows, " << st.kicks << " kicks, " << st.self_touches
        << " self touches, " << st.intercepted << " intercepted, " << st.contested << " contested, "
        << st.segment_ended << " ended by a stoppage)";
    if (r->damaged_lines > 0) {
      out << "; " << r->damaged_lines << " damaged lines skipped, first at " << r->first_damage;
    }
    out << "\n";
  }
  out << "total: " << logs_ok << " of " << flags.logs.size() << " logs";
  for (const auto& [team, n] : total) {
    out << ", " << team << " " << n << " samples";
  }
  out << " -> " << flags.out << "\n";
  return rc;
}

}  // namespace kickoff::cli
