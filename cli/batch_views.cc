// The CLI's views of a batch (cli/api_commands.h): the progress line, the
// outcome summary, the results and datasets in their formats, the summary
// per pairing.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "cli/api_commands.h"
#include "cli/exit_code.h"
#include "cli/preflight.h"
#include "client/routes.h"
#include "core/batch_spec.h"
#include "core/messages.h"
#include "core/server_spec.h"
#include "core/strict_json.h"
#include "core/team_spec.h"
#include "core/token_file.h"
#include "core/utf8.h"

namespace kickoff::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Clock(double seconds) {
  int64_t s = static_cast<int64_t>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", static_cast<long long>(s / 3600),
                static_cast<long long>(s / 60 % 60), static_cast<long long>(s % 60));
  return buf;
}

std::string ScoreOf(const msg::MatchRow& m) {
  if (!m.left_score || !m.right_score) {
    return "-";
  }
  std::string s = std::to_string(*m.left_score) + "-" + std::to_string(*m.right_score);
  if (m.left_penalty && m.right_penalty) {
    s += " (" + std::to_string(*m.left_penalty) + "-" + std::to_string(*m.right_penalty) + " pen)";
  }
  return s;
}

std::string Duration(const msg::MatchRow& m) {
  if (!m.duration_ms) {
    return "-";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1fs", static_cast<double>(*m.duration_ms) / 1000.0);
  return buf;
}

std::string LogOf(const msg::MatchRow& m, const std::string& root) {
  for (const msg::StoredArtifact& a : m.artifacts) {
    if (a.name == "game.rcg.gz") {
      // Where the coordinator keeps it, under its data directory.
      return (root.empty() ? "" : (fs::path(root) / "").string()) + "artifacts/" +
             std::to_string(m.task) + "/game.rcg.gz";
    }
  }
  return "-";
}

// Why a match did not complete: the runner's detail, else the task's last
// error; "" for a completed match.
std::string ReasonOf(const msg::MatchRow& m) {
  if (m.outcome == "completed") {
    return "";
  }
  for (const std::optional<std::string>* why : {&m.detail, &m.error}) {
    if (*why && !(*why)->empty()) {
      return **why;
    }
  }
  return "";
}

// The first line of text, cut to at most max bytes (on a UTF-8 boundary).
std::string ShortLine(const std::string& text, size_t max) {
  const std::string line = text.substr(0, text.find('\n'));
  return line.size() <= max ? ValidUtf8(line) : Utf8Head(line, max - 3) + "...";
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) {
    return s;
  }
  std::string q = "\"";
  for (char c : s) {
    q += c == '"' ? "\"\"" : std::string(1, c);
  }
  return q + "\"";
}

// A reply read into its type: the call's error, or the type's.
}  // namespace

std::string ProgressLine(const msg::BatchStatus& b) {
  const msg::BatchStatus::Matches& m = b.matches;
  std::ostringstream line;
  line << b.name << " #" << b.id << ": " << m.done << "/" << m.planned << " done, " << m.failed
       << " failed, " << b.match_tasks.leased << " running";
  if (m.waiting_for_training > 0) {
    line << ", " << m.waiting_for_training << " wait for training";
  }
  if (m.not_played > 0) {
    line << ", " << m.not_played
         << (b.state == "cancelled" ? " not played (cancelled before training ended)"
                                    : " not played (their models were not trained)");
  }
  if (b.matches_per_hour) {
    line << ", " << std::fixed << std::setprecision(0) << *b.matches_per_hour << " matches/h";
  }
  if (b.eta_seconds && b.state == "running") {
    line << ", ETA " << Clock(*b.eta_seconds);
  }
  for (auto [kind, counts] :
       {std::pair{"extract", &b.extract_tasks}, std::pair{"train", &b.train_tasks}}) {
    if (counts->Total() > 0) {
      line << ", " << kind << " " << counts->done << "/" << counts->Total();
    }
  }
  return line.str();
}

std::string OutcomeSummary(const msg::BatchResults& results) {
  std::map<std::string, int64_t> counts;
  // outcome -> first line of each distinct reason, in the order first seen, with its count.
  std::map<std::string, std::vector<std::pair<std::string, int64_t>>> reasons;
  for (const msg::MatchRow& m : results.matches) {
    const std::string& state = m.state;
    std::string outcome = m.outcome.value_or("");
    if (outcome.empty()) {
      if (state != "failed" && state != "cancelled") {
        continue;  // still to be played
      }
      outcome = state;
    }
    ++counts[outcome];
    const std::string reason = ShortLine(ReasonOf(m), 200);
    if (reason.empty() && outcome == "completed") {
      continue;
    }
    auto& seen = reasons[outcome];
    auto it =
        std::find_if(seen.begin(), seen.end(), [&](const auto& r) { return r.first == reason; });
    if (it == seen.end()) {
      seen.emplace_back(reason, 1);
    } else {
      ++it->second;
    }
  }
  if (counts.empty()) {
    return "";
  }
  std::ostringstream out;
  out << "outcomes:";
  const char* sep = " ";
  for (const auto& [outcome, n] : counts) {
    out << sep << n << " " << outcome;
    sep = ", ";
  }
  out << "\n";
  for (const auto& [outcome, seen] : reasons) {
    for (const auto& [reason, n] : seen) {
      out << "  " << outcome << " (" << n << (n == 1 ? " match" : " matches")
          << "): " << (reason.empty() ? "no reason recorded" : reason) << "\n";
    }
  }
  return out.str();
}

Result<std::string> FormatResults(const msg::BatchResults& results, const std::string& format,
                                  const std::string& log_root) {
  std::ostringstream out;
  const std::vector<msg::MatchRow>& ms = results.matches;
  if (format == "json") {
    json rows = json::array();
    for (const msg::MatchRow& m : ms) {
      rows.push_back(msg::BatchResults::RowJson(m));
    }
    return DumpJson(rows, 2) + "\n";
  }
  if (format == "csv") {
    out << "index,left,right,left_score,right_score,left_penalty,right_penalty,outcome,state,"
           "duration_s,log,"
           "worker,reason\n";
    auto num = [](const std::optional<int64_t>& v) { return v ? std::to_string(*v) : ""; };
    for (const msg::MatchRow& m : ms) {
      out << m.index << "," << CsvField(m.left) << "," << CsvField(m.right) << ","
          << num(m.left_score) << "," << num(m.right_score) << "," << num(m.left_penalty) << ","
          << num(m.right_penalty) << "," << m.outcome.value_or("") << "," << m.state << ","
          << (m.duration_ms ? std::to_string(static_cast<double>(*m.duration_ms) / 1000.0) : "")
          << "," << (LogOf(m, log_root) == "-" ? "" : CsvField(LogOf(m, log_root))) << ","
          << m.worker.value_or("") << "," << CsvField(ShortLine(ReasonOf(m), 1000)) << "\n";
    }
    return out.str();
  }
  if (format != "text" && format != "md") {
    return kickoff::Status::InvalidArgument("--format takes text, csv, json or md, not '" + format +
                                            "'");
  }
  const bool md = format == "md";
  const std::vector<std::string> head = {"#",        "left",   "right", "score", "outcome",
                                         "duration", "worker", "log",   "reason"};
  std::vector<std::vector<std::string>> rows;
  for (const msg::MatchRow& m : ms) {
    std::string reason = ShortLine(ReasonOf(m), 60);
    if (md) {
      for (size_t at = 0; (at = reason.find('|', at)) != std::string::npos; at += 2) {
        reason.replace(at, 1, "\\|");
      }
    }
    rows.push_back({std::to_string(m.index), m.left, m.right, ScoreOf(m),
                    m.outcome.value_or(m.state), Duration(m), m.worker.value_or("-"),
                    LogOf(m, log_root), reason.empty() ? "-" : reason});
  }
  std::vector<size_t> w(head.size());
  for (size_t c = 0; c < head.size(); ++c) {
    w[c] = head[c].size();
    for (const auto& r : rows) {
      w[c] = std::max(w[c], r[c].size());
    }
  }
  auto line = [&](const std::vector<std::string>& r) {
    for (size_t c = 0; c < r.size(); ++c) {
      if (md) {
        out << "| " << r[c] << " ";
      } else {
        out << std::left << std::setw(static_cast<int>(w[c]) + 2) << r[c];
      }
    }
    out << (md ? "|\n" : "\n");
  };
  line(head);
  if (md) {
    for (size_t c = 0; c < head.size(); ++c) {
      out << "|---";
    }
    out << "|\n";
  }
  for (const auto& r : rows) {
    line(r);
  }
  return out.str();
}

Result<std::string> FormatDatasets(const msg::DatasetList& datasets, const std::string& format) {
  if (format == "json") {
    return DumpJson(datasets.ToJson(), 2) + "\n";
  }
  if (format != "text") {
    return kickoff::Status::InvalidArgument("--format: \"" + format +
                                            "\" is not one of text, json");
  }
  if (datasets.datasets.empty()) {
    return std::string("no dataset shards yet\n");
  }
  std::ostringstream o;
  char line[160];
  std::snprintf(line, sizeof line, "%-20s %-5s %10s %7s  %s\n", "team", "level", "samples",
                "shards", "batches");
  o << line;
  for (const msg::DatasetSum& d : datasets.datasets) {
    std::string batches;
    for (int64_t b : d.batches) {
      if (!batches.empty()) {
        batches += ',';
      }
      batches += std::to_string(b);
    }
    std::snprintf(line, sizeof line, "%-20s %-5s %10lld %7lld  %s\n", d.team.c_str(),
                  std::string(Name(d.level)).c_str(), static_cast<long long>(d.samples),
                  static_cast<long long>(d.shards), batches.c_str());
    o << line;
  }
  return o.str();
}

std::string SummaryTable(const msg::BatchResults& results) {
  struct Row {
    int64_t n = 0, gf = 0, ga = 0, w = 0, d = 0, l = 0;
  };
  // The first team of a pairing (in order of appearance) is the one whose view is shown.
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::pair<std::string, std::string>, Row> rows;
  int64_t left_out = 0;
  for (const msg::MatchRow& m : results.matches) {
    const std::string& a = m.left;
    const std::string& b = m.right;
    auto key = std::make_pair(a, b);
    bool flipped = false;
    if (rows.count(key) == 0 && rows.count({b, a}) != 0) {
      key = {b, a};
      flipped = true;
    } else if (rows.count(key) == 0) {
      order.push_back(key);
      rows[key];
    }
    if (m.outcome != "completed" || !m.left_score || !m.right_score) {
      ++left_out;
      continue;
    }
    int64_t gf = *m.left_score, ga = *m.right_score;
    if (flipped) {
      std::swap(gf, ga);
    }
    Row& r = rows[key];
    ++r.n;
    r.gf += gf;
    r.ga += ga;
    (gf > ga ? r.w : (gf == ga ? r.d : r.l))++;
  }
  // Name columns as wide as their longest name (at least the old 30 and 16), two spaces apart.
  size_t team_w = 28, opp_w = 14;
  for (const auto& key : order) {
    team_w = std::max(team_w, key.first.size());
    opp_w = std::max(opp_w, key.second.size());
  }
  const int tw = static_cast<int>(team_w) + 2, ow = static_cast<int>(opp_w) + 2;
  std::ostringstream out;
  out << std::left << std::setw(tw) << "team" << std::setw(ow) << "opponent" << std::setw(9)
      << "matches" << std::setw(16) << "for - against"
      << "W-D-L\n";
  for (const auto& key : order) {
    const Row& r = rows[key];
    char score[48] = "-";
    if (r.n > 0) {
      std::snprintf(score, sizeof score, "%.2f - %.2f", static_cast<double>(r.gf) / r.n,
                    static_cast<double>(r.ga) / r.n);
    }
    out << std::left << std::setw(tw) << key.first << std::setw(ow) << key.second << std::setw(9)
        << r.n << std::setw(16) << score << r.w << "-" << r.d << "-" << r.l << "\n";
  }
  if (left_out > 0) {
    out << left_out << " matches did not complete and are left out\n";
  }
  return out.str();
}

}  // namespace kickoff::cli
