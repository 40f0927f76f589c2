// The views of a batch (reports/batch_views.h): the progress line, the
// outcome summary, the results and datasets in their formats, the summary
// per pairing.
#include "reports/batch_views.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "core/messages.h"
#include "core/printable.h"
#include "core/utf8.h"
#include "reports/report_command.h"

namespace kickoff::reports {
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
    if (a.name == "game.rcg.gz" && !a.shared_path.empty()) {
      return "ROOT/" + a.shared_path;  // under the shared artifact root (--artifact-root)
    }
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
      return **why;  // a worker's text: shown through Printable
    }
  }
  return "";
}

// The first line of text, cut to at most max bytes (on a UTF-8 boundary).
std::string ShortLine(const std::string& text, size_t max) {
  const std::string line = text.substr(0, text.find('\n'));
  return line.size() <= max ? ValidUtf8(line) : Utf8Head(line, max - 3) + "...";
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
  if (m.not_needed > 0) {
    line << ", " << m.not_needed << " not needed";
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
  if (b.sequential && b.sequential->verdict.empty()) {
    const msg::SequentialView& v = *b.sequential;
    line << ", LLR " << Fixed(v.llr, 2) << " [" << Fixed(v.lower, 2) << ", " << Fixed(v.upper, 2)
         << "] after " << v.units << "/" << v.units_planned << " units";
    if (v.test == "head_to_head") {
      line << ", Elo " << Signed(v.elo.value, 0) << " [" << Signed(v.elo.low, 0) << ", "
           << Signed(v.elo.high, 0) << "]";
    } else {
      line << ", goals " << Signed(v.goals.value, 2) << " [" << Signed(v.goals.low, 2) << ", "
           << Signed(v.goals.high, 2) << "]";
    }
  } else if (b.sequential) {
    line << ", " << b.sequential->verdict
         << (b.sequential->verdict == "inconclusive" ? "" : " accepted");
  }
  return Printable(line.str());  // the batch's name and state are the coordinator's
}

std::string SequentialLine(const msg::SequentialView& v) {
  std::ostringstream line;
  if (v.verdict == "H0" || v.verdict == "H1") {
    line << v.verdict << " accepted after " << v.decision_matches.value_or(0) << " of "
         << v.matches_planned << " matches (LLR " << Fixed(v.decision_llr.value_or(0), 2)
         << (v.verdict == "H1" ? " >= " : " <= ") << Fixed(v.verdict == "H1" ? v.upper : v.lower, 2)
         << ")";
    return Printable(line.str());
  }
  line << (v.verdict == "inconclusive" ? "inconclusive: no decision after " : "sequential: ")
       << v.matches_counted << " of " << v.matches_planned << " matches in " << v.units << " of "
       << v.units_planned << " units, LLR " << Fixed(v.llr, 2) << " in [" << Fixed(v.lower, 2)
       << ", " << Fixed(v.upper, 2) << "]";
  if (v.test == "head_to_head") {
    line << ", Elo " << Signed(v.elo.value, 1) << " [" << Signed(v.elo.low, 1) << ", "
         << Signed(v.elo.high, 1) << "]";
  } else {
    line << ", goal difference " << Signed(v.goals.value, 2) << " [" << Signed(v.goals.low, 2)
         << ", " << Signed(v.goals.high, 2) << "] per match";
  }
  return Printable(line.str());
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
    out << sep << n << " " << Printable(outcome);
    sep = ", ";
  }
  out << "\n";
  for (const auto& [outcome, seen] : reasons) {
    for (const auto& [reason, n] : seen) {
      out << "  " << Printable(outcome) << " (" << n << (n == 1 ? " match" : " matches")
          << "): " << (reason.empty() ? "no reason recorded" : Printable(reason)) << "\n";
    }
  }
  return out.str();
}

Report ResultsReport(const msg::BatchResults& results, const std::string& log_root) {
  Report r;
  View view{{"#", "left", "right", "score", "outcome", "duration", "worker", "log", "reason"}, {}};
  r.data.keys = {"index",        "left",          "right",   "left_score", "right_score",
                 "left_penalty", "right_penalty", "outcome", "state",      "duration_s",
                 "log",          "worker",        "reason"};
  auto value = [](const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  json rows = json::array();
  for (const msg::MatchRow& m : results.matches) {
    const std::string reason = ShortLine(ReasonOf(m), 60);
    const std::string log = LogOf(m, log_root);
    view.rows.push_back({std::to_string(m.index), m.left, m.right, ScoreOf(m),
                         m.outcome.value_or(m.state), Duration(m), m.worker.value_or("-"), log,
                         reason.empty() ? "-" : reason});
    r.data.rows.push_back(
        {m.index, m.left, m.right, value(m.left_score), value(m.right_score), value(m.left_penalty),
         value(m.right_penalty), value(m.outcome), m.state,
         m.duration_ms ? json(static_cast<double>(*m.duration_ms) / 1000.0) : json(nullptr),
         log == "-" ? json(nullptr) : json(log), value(m.worker),
         ReasonOf(m).empty() ? json(nullptr) : json(ShortLine(ReasonOf(m), 1000))});
    rows.push_back(msg::BatchResults::RowJson(m));
  }
  r.views.push_back(std::move(view));
  r.json_document = std::move(rows);  // each row whole, with its provenance
  return r;
}

Report DatasetsReport(const msg::DatasetList& datasets) {
  Report r;
  r.text_when_empty = "no dataset shards yet";
  View view{{"team", "sampling", "level", "samples", "shards", "batches"}, {}};
  r.data.keys = {"team", "sampling", "level", "samples", "shards", "batches"};
  for (const msg::DatasetSum& d : datasets.datasets) {
    std::string batches;
    for (int64_t b : d.batches) {
      // Not ("," or "") + to_string: GCC 12 at -O3 warns (-Wrestrict) on that temporary.
      if (!batches.empty()) {
        batches += ',';
      }
      batches += std::to_string(b);
    }
    const std::string sampling(Name(d.sampling));
    view.rows.push_back({d.team, sampling, std::string(Name(d.level)), std::to_string(d.samples),
                         std::to_string(d.shards), batches});
    r.data.rows.push_back(
        {d.team, sampling, std::string(Name(d.level)), d.samples, d.shards, d.batches});
  }
  r.views.push_back(std::move(view));
  r.json_document = datasets.ToJson();  // the coordinator's answer, as it came
  return r;
}

std::string SummaryTable(const msg::BatchResults& results) {
  // The first team of a pairing (in order of appearance) is the one whose view is shown.
  std::vector<std::pair<std::string, std::string>> pairings;
  for (const msg::MatchRow& m : results.matches) {
    if (std::find(pairings.begin(), pairings.end(), std::make_pair(m.left, m.right)) ==
            pairings.end() &&
        std::find(pairings.begin(), pairings.end(), std::make_pair(m.right, m.left)) ==
            pairings.end()) {
      pairings.emplace_back(m.left, m.right);
    }
  }
  const std::vector<analysis::MatchRecord> records = RecordsOf(results);
  Report r;
  View view{{"team", "opponent", "matches", "for - against", "W-D-L"}, {}};
  int64_t left_out = 0;
  for (const auto& [team, opponent] : pairings) {
    const analysis::TeamView v = analysis::ViewOf(records, team, opponent);
    left_out += v.LeftOut();
    view.rows.push_back(
        {team, opponent, std::to_string(v.valid),
         v.valid > 0 ? Fixed(v.mean_for, 2) + " - " + Fixed(v.mean_against, 2) : "-",
         std::to_string(v.wins) + "-" + std::to_string(v.draws) + "-" + std::to_string(v.losses)});
  }
  r.views.push_back(std::move(view));
  if (left_out > 0) {
    r.notes.push_back(std::to_string(left_out) + " matches did not complete and are left out");
  }
  return Render(r, Format::kText);
}

}  // namespace kickoff::reports
