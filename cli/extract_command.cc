#include "cli/extract_command.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "analysis/dataset_writer.h"
#include "core/printable.h"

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

Result<std::vector<Sampling>> ParseSamplings(const std::string& sampling) {
  if (sampling == "all") {
    return std::vector<Sampling>{Sampling::kPass, Sampling::kPossession};
  }
  if (auto m = ParseSampling(sampling)) {
    return std::vector<Sampling>{*m};
  }
  return Status::InvalidArgument("--sampling: \"" + sampling +
                                 "\" is not one of pass, possession, all");
}

namespace {

// Samples per team and kind ("samples", or "pass samples" and "possession
// samples" when both were asked).
using Totals = std::map<std::pair<std::string, std::string>, int64_t>;

// "LEFT 57 samples" per team, then what each sampling dropped.
void PrintLog(const std::string& log, const analysis::ExtractResult& r,
              const std::vector<Sampling>& sampling, Totals* total, std::ostream& out) {
  out << log << ":";
  std::pair<std::string, std::string> last;
  for (const auto& s : r.shards) {
    std::pair<std::string, std::string> what{s.team,
                                             sampling.size() == 1 && s.sampling == Sampling::kPass
                                                 ? "samples"
                                                 : std::string(Name(s.sampling)) + " samples"};
    if (what != last) {
      out << (last.first.empty() ? " " : ", ") << s.team << " " << s.samples << " " << what.second;
      (*total)[what] += s.samples;
      last = std::move(what);
    }
  }
  const char* sep = " (";
  if (std::find(sampling.begin(), sampling.end(), Sampling::kPass) != sampling.end()) {
    const auto& st = r.stats;
    out << sep << st.shows << " shows, " << st.kicks << " kicks, " << st.self_touches
        << " self touches, " << st.intercepted << " intercepted, " << st.contested << " contested, "
        << st.segment_ended << " ended by a stoppage";
    sep = "; ";
  }
  if (r.possession) {
    const auto& p = *r.possession;
    out << sep << "possession: " << p.shows << " shows, " << p.held << " held, " << p.self_labels
        << " labelled with their holder, " << p.lost << " lost to the opponent, " << p.segment_ended
        << " ended by a stoppage";
  }
  out << ")";
  if (r.damaged_lines > 0) {
    out << "; " << r.damaged_lines << " damaged lines skipped, first at " << r.first_damage;
  }
  out << "\n";
}

}  // namespace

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
  Result<std::vector<Sampling>> sampling = ParseSamplings(flags.sampling);
  if (!sampling.ok()) {
    err << "kickoff extract: " << sampling.status().message() << "\n";
    return 2;
  }
  analysis::ExtractOptions o;
  o.teams = flags.teams;
  o.levels = *levels;
  o.sampling = *sampling;
  o.out_dir = flags.out;
  o.gzip = flags.gzip;
  o.strict = flags.strict;
  int rc = 0;
  Totals total;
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
      err << "kickoff extract: " << PrintableLines(r.status().message()) << "\n";  // quotes a log
      const bool io = r.status().code() == StatusCode::kIoError ||
                      r.status().code() == StatusCode::kResourceExhausted;
      rc = io ? 1 : (rc == 1 ? 1 : 2);
      continue;
    }
    ++logs_ok;
    PrintLog(log, *r, *sampling, &total, out);
  }
  out << "total: " << logs_ok << " of " << flags.logs.size() << " logs";
  for (const auto& [what, n] : total) {
    out << ", " << what.first << " " << n << " " << what.second;
  }
  out << " -> " << flags.out << "\n";
  return rc;
}

}  // namespace kickoff::cli
