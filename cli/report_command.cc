#include "cli/report_command.h"

#include <cstdio>
#include <map>
#include <sstream>

#include "cli/exit_code.h"
#include "client/routes.h"
#include "core/batch_spec.h"
#include "core/utf8.h"

namespace kickoff::cli {

using nlohmann::json;

namespace {

std::string Fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string Signed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%+.*f", decimals, v);
  return buf;
}

std::string PValue(const analysis::TestResult& t) {
  if (!t.valid) {
    return "-";
  }
  return t.p < 0.001 ? "<0.001" : Fixed(t.p, 3);
}

std::string ScoreCell(const analysis::TeamView& v) {
  if (v.valid == 0) {
    return "- (n=0)";
  }
  return Fixed(v.mean_for, 1) + " – " + Fixed(v.mean_against, 1) +
         " (n=" + std::to_string(v.valid) + ")";
}

std::string Wdl(const analysis::TeamView& v) {
  return std::to_string(v.wins) + "-" + std::to_string(v.draws) + "-" + std::to_string(v.losses);
}

std::string GoalDiffCell(const analysis::TeamView& v) {
  if (v.valid == 0) {
    return "-";
  }
  return Signed(v.goal_difference.mean, 2) + " [" + Signed(v.goal_difference.ci95.low, 2) + ", " +
         Signed(v.goal_difference.ci95.high, 2) + "]";
}

std::string WinRateCell(const analysis::TeamView& v) {
  if (v.valid == 0) {
    return "-";
  }
  return Fixed(v.win_rate, 2) + " [" + Fixed(v.win_rate_ci.low, 2) + ", " +
         Fixed(v.win_rate_ci.high, 2) + "]";
}

std::string LeftOutText(const analysis::TeamView& v) {
  std::string s;
  for (const auto& [outcome, n] : v.left_out) {
    s += (s.empty() ? "" : ", ") + std::to_string(n) + " " + outcome;
  }
  return s;
}

// Pads s to width display columns (the en dash is one column, three bytes).
std::string Pad(const std::string& s, size_t width) {
  size_t cols = 0;
  for (unsigned char c : s) {
    cols += (c & 0xC0) != 0x80 ? 1 : 0;
  }
  return cols >= width ? s + " " : s + std::string(width - cols, ' ');
}

json ViewJson(const analysis::TeamView& v) {
  return {
      {"team", v.team},
      {"valid", v.valid},
      {"left_out", v.left_out},
      {"mean_for", v.mean_for},
      {"mean_against", v.mean_against},
      {"wins", v.wins},
      {"draws", v.draws},
      {"losses", v.losses},
      {"goal_diff",
       {{"mean", v.goal_difference.mean},
        {"sd", v.goal_difference.sd},
        {"ci95", {v.goal_difference.ci95.low, v.goal_difference.ci95.high}}}},
      {"win_rate", {{"rate", v.win_rate}, {"wilson95", {v.win_rate_ci.low, v.win_rate_ci.high}}}}};
}

json TestJson(const analysis::TestResult& t) {
  if (!t.valid) {
    return nullptr;
  }
  return {{"statistic", t.statistic}, {"df", t.df}, {"p", t.p}};
}

// A batch: its status, its spec as submitted and its results, each read
// into its type.
struct FetchedBatch {
  msg::BatchStatus status;
  BatchSpec spec;
  msg::BatchResults results;
};

Result<FetchedBatch> FetchBatch(client::ApiClient& api, const std::string& id) {
  FetchedBatch f;
  auto b = api.Call("GET", client::routes::Batch(id));
  if (!b.ok()) {
    return b.status();
  }
  KICKOFF_ASSIGN_OR_RETURN(f.status, msg::BatchStatus::FromJson(*b, "the batch's status"));
  KICKOFF_ASSIGN_OR_RETURN(f.spec, ParseBatchSpec(f.status.spec, "the batch's spec"));
  auto r = api.Call("GET", client::routes::BatchResults(id));
  if (!r.ok()) {
    return r.status();
  }
  KICKOFF_ASSIGN_OR_RETURN(f.results, msg::BatchResults::FromJson(*r, "the batch's results"));
  return f;
}

int ApiFailure(std::ostream& err, const std::string& what, const kickoff::Status& s) {
  err << what << ": " << s.message() << "\n";
  return ExitCodeFor(s);
}

}  // namespace

std::vector<analysis::MatchRecord> RecordsOf(const msg::BatchResults& results) {
  std::vector<analysis::MatchRecord> out;
  for (const msg::MatchRow& m : results.matches) {
    analysis::MatchRecord r;
    r.left = m.left;
    r.right = m.right;
    if (m.left_score && m.right_score) {
      r.left_score = static_cast<int>(*m.left_score);
      r.right_score = static_cast<int>(*m.right_score);
    }
    r.outcome = m.outcome.value_or("");
    out.push_back(std::move(r));
  }
  return out;
}

namespace {

std::string Table3Json(const analysis::Table3& t, const std::string& title) {
  json rows = json::array();
  for (const auto& r : t.rows) {
    rows.push_back({{"opponent", r.opponent},
                    {"baseline", ViewJson(r.baseline)},
                    {"candidate", ViewJson(r.candidate)},
                    {"goal_diff_change", r.difference.goal_diff_change},
                    {"welch_t", TestJson(r.difference.goal_diff_test)}});
  }
  return DumpJson(json{{"title", title},
                       {"baseline", t.baseline},
                       {"candidate", t.candidate},
                       {"test", "Welch's two-sided t-test on per-match goal differences"},
                       {"rows", rows}},
                  2) +
         "\n";
}

std::string Table3Csv(const analysis::Table3& t) {
  std::ostringstream o;
  o << "opponent,team,role,valid,left_out,mean_for,mean_against,wins,draws,losses,goal_diff,goal_"
       "diff_ci_low,"
       "goal_diff_ci_high,win_rate,win_rate_ci_low,win_rate_ci_high,goal_diff_change,welch_t,"
       "welch_df,p\n";
  for (const auto& r : t.rows) {
    for (const auto* v : {&r.baseline, &r.candidate}) {
      const bool cand = v == &r.candidate;
      o << r.opponent << "," << v->team << "," << (cand ? "candidate" : "baseline") << ","
        << v->valid << "," << v->LeftOut() << "," << Fixed(v->mean_for, 4) << ","
        << Fixed(v->mean_against, 4) << "," << v->wins << "," << v->draws << "," << v->losses << ","
        << Fixed(v->goal_difference.mean, 4) << "," << Fixed(v->goal_difference.ci95.low, 4) << ","
        << Fixed(v->goal_difference.ci95.high, 4) << "," << Fixed(v->win_rate, 4) << ","
        << Fixed(v->win_rate_ci.low, 4) << "," << Fixed(v->win_rate_ci.high, 4);
      const auto& test = r.difference.goal_diff_test;
      if (cand && test.valid) {
        o << "," << Fixed(r.difference.goal_diff_change, 4) << "," << Fixed(test.statistic, 4)
          << "," << Fixed(test.df, 2) << "," << Fixed(test.p, 4) << "\n";
      } else {
        o << ",,,,\n";
      }
    }
  }
  return o.str();
}

std::string Table3Markdown(const analysis::Table3& t, const std::string& title) {
  std::ostringstream o;
  o << "**" << title << "**\n\n";
  o << "| opponent | " << t.baseline << " | " << t.candidate << " | " << t.candidate << " − "
    << t.baseline << " goal diff | p (Welch) |\n|---|---|---|---|---|\n";
  for (const auto& r : t.rows) {
    o << "| " << r.opponent << " | " << ScoreCell(r.baseline) << " | " << ScoreCell(r.candidate)
      << " | "
      << (r.difference.goal_diff_test.valid ? Signed(r.difference.goal_diff_change, 2) : "-")
      << " | " << PValue(r.difference.goal_diff_test) << " |\n";
  }
  o << "\n| opponent | team | W-D-L | goal diff [95% CI] | win rate [95% Wilson] | left out |\n"
       "|---|---|---|---|---|---|\n";
  for (const auto& r : t.rows) {
    for (const auto* v : {&r.baseline, &r.candidate}) {
      o << "| " << r.opponent << " | " << v->team << " | " << Wdl(*v) << " | " << GoalDiffCell(*v)
        << " | " << WinRateCell(*v) << " | " << (v->LeftOut() > 0 ? LeftOutText(*v) : "0")
        << " |\n";
    }
  }
  o << "\nCells: mean goals for – against per match from the team's side (n = valid matches). "
       "Goal difference with a 95% t interval, win rate with a 95% Wilson interval; the test is "
       "Welch's "
       "two-sided t-test on per-match goal differences.\n";
  return o.str();
}

std::string Table3Text(const analysis::Table3& t, const std::string& title) {
  std::ostringstream o;
  o << title << "\n";
  o << Pad("opponent", 16) << Pad(t.baseline, 22) << Pad(t.candidate, 22)
    << "goal diff change   p (Welch)\n";
  for (const auto& r : t.rows) {
    o << Pad(r.opponent, 16) << Pad(ScoreCell(r.baseline), 22) << Pad(ScoreCell(r.candidate), 22)
      << Pad(r.difference.goal_diff_test.valid ? Signed(r.difference.goal_diff_change, 2) : "-", 19)
      << PValue(r.difference.goal_diff_test) << "\n";
  }
  o << "\n"
    << Pad("opponent", 16) << Pad("team", 16) << Pad("W-D-L", 10) << Pad("goal diff [95% CI]", 24)
    << "win rate [95% Wilson]\n";
  std::string left_out;
  for (const auto& r : t.rows) {
    for (const auto* v : {&r.baseline, &r.candidate}) {
      o << Pad(v == &r.baseline ? r.opponent : "", 16) << Pad(v->team, 16) << Pad(Wdl(*v), 10)
        << Pad(GoalDiffCell(*v), 24) << WinRateCell(*v) << "\n";
      if (v->LeftOut() > 0) {
        left_out +=
            (left_out.empty() ? "" : "; ") + v->team + " v " + r.opponent + ": " + LeftOutText(*v);
      }
    }
  }
  o << "\nleft out (not completed): " << (left_out.empty() ? "none" : left_out) << "\n";
  o << "Cells: mean goals for – against per match, from the team's side whichever side it played "
       "(n = valid "
       "matches).\nGoal difference: mean with a 95% t interval; win rate with a 95% Wilson "
       "interval; p: Welch's "
       "two-sided t-test of the candidate's against the baseline's per-match goal differences.\n";
  return o.str();
}

}  // namespace

Result<std::string> FormatTable3(const analysis::Table3& t, const std::string& title,
                                 const std::string& format) {
  if (format == "json") {
    return Table3Json(t, title);
  }
  if (format == "csv") {
    return Table3Csv(t);
  }
  if (format == "md") {
    return Table3Markdown(t, title);
  }
  if (format != "text") {
    return kickoff::Status::InvalidArgument("--format: \"" + format +
                                            "\" is not one of text, md, csv, json");
  }
  return Table3Text(t, title);
}

int ReportTable3(client::ApiClient& api, const Table3Flags& flags, std::ostream& out,
                 std::ostream& err) {
  if (flags.batches.empty()) {
    err << "kickoff report table3: --batch is required\n";
    return 2;
  }
  if (flags.baseline.empty() != flags.candidate.empty()) {
    err << "kickoff report table3: give --baseline and --candidate together\n";
    return 2;
  }
  std::vector<analysis::MatchRecord> records;
  std::string baseline = flags.baseline, candidate = flags.candidate, names;
  for (const std::string& id : flags.batches) {
    Result<FetchedBatch> b = FetchBatch(api, id);
    if (!b.ok()) {
      return ApiFailure(err, "kickoff report table3: batch " + id, b.status());
    }
    if (baseline.empty()) {
      baseline = b->spec.report.baseline;
      candidate = b->spec.report.candidate;
    }
    names += (names.empty() ? "" : ", ") + id + " (" + b->status.name + ")";
    // A batch that plays matchups after training (the study's second part)
    // is reported on those matches only: the first part built the datasets.
    msg::BatchResults& results = b->results;
    const int64_t first_part = b->spec.MatchesBeforeTraining();
    if (first_part < b->spec.MatchCount()) {
      std::erase_if(results.matches, [&](const msg::MatchRow& m) { return m.index < first_part; });
      names += " after training";
    }
    auto rs = RecordsOf(results);
    records.insert(records.end(), rs.begin(), rs.end());
  }
  if (baseline.empty() || candidate.empty()) {
    err << "kickoff report table3: batch " << flags.batches[0]
        << " has no report section with a baseline and a candidate: give --baseline and "
           "--candidate\n";
    return 2;
  }
  analysis::Table3 t = analysis::BuildTable3(records, baseline, candidate);
  if (t.rows.empty()) {
    err << "kickoff report table3: neither " << baseline << " nor " << candidate
        << " plays in batch " << names << "\n";
    return 2;
  }
  auto text = FormatTable3(
      t,
      "Table 3: " + candidate + " (candidate) against " + baseline + " (baseline); batch " + names,
      flags.format);
  if (!text.ok()) {
    err << "kickoff report table3: " << text.status().message() << "\n";
    return 2;
  }
  out << *text;
  return 0;
}

std::vector<CompareRow> ComparePairings(
    const std::vector<std::pair<std::string, std::string>>& pairings,
    const std::vector<analysis::MatchRecord>& old_records,
    const std::vector<analysis::MatchRecord>& new_records, double alpha) {
  std::vector<CompareRow> rows;
  for (const auto& [team, opponent] : pairings) {
    CompareRow r;
    r.team = team;
    r.opponent = opponent;
    r.old_view = analysis::ViewOf(old_records, team, opponent);
    r.new_view = analysis::ViewOf(new_records, team, opponent);
    if (r.old_view.valid == 0 && r.old_view.LeftOut() == 0) {
      continue;  // not played in the old batch
    }
    r.difference = analysis::Difference(r.old_view, r.new_view);
    const auto& d = r.difference;
    r.regressed =
        (d.goal_diff_test.valid && d.goal_diff_change < 0 && d.goal_diff_test.p < alpha) ||
        (d.win_rate_test.valid && d.win_rate_change < 0 && d.win_rate_test.p < alpha);
    rows.push_back(std::move(r));
  }
  return rows;
}

Result<std::string> FormatCompare(const std::vector<CompareRow>& rows, const std::string& title,
                                  double alpha, const std::string& format) {
  int regressions = 0;
  for (const auto& r : rows) {
    regressions += r.regressed ? 1 : 0;
  }
  std::ostringstream o;
  if (format == "json") {
    json j = json::array();
    for (const auto& r : rows) {
      j.push_back({{"team", r.team},
                   {"opponent", r.opponent},
                   {"old", ViewJson(r.old_view)},
                   {"new", ViewJson(r.new_view)},
                   {"goal_diff_change", r.difference.goal_diff_change},
                   {"goal_diff_test", TestJson(r.difference.goal_diff_test)},
                   {"win_rate_change", r.difference.win_rate_change},
                   {"win_rate_test", TestJson(r.difference.win_rate_test)},
                   {"regressed", r.regressed}});
    }
    return DumpJson(json{{"title", title},
                         {"alpha", alpha},
                         {"regressions", regressions},
                         {"pairings", j}},
                    2) +
           "\n";
  }
  const bool md = format == "md";
  if (!md && format != "text") {
    return kickoff::Status::InvalidArgument("--format: \"" + format +
                                            "\" is not one of text, md, json");
  }
  auto change = [](const analysis::TeamView& a, const analysis::TeamView& b, double d,
                   int decimals) {
    return a.valid == 0 || b.valid == 0 ? std::string("-") : Signed(d, decimals);
  };
  if (md) {
    o << "**" << title
      << "**\n\n| team | opponent | old goal diff (n) | new goal diff (n) | change | p (Welch) | "
         "old win rate | new win rate | change | p (z) | "
         "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  } else {
    o << title << "\n"
      << Pad("team", 14) << Pad("opponent", 14) << Pad("goal diff old → new", 26)
      << Pad("change", 8) << Pad("p", 8) << Pad("win rate old → new", 20) << Pad("change", 8)
      << Pad("p", 8) << "\n";
  }
  for (const auto& r : rows) {
    const auto& d = r.difference;
    const std::string gd = (r.old_view.valid ? Signed(r.old_view.goal_difference.mean, 2) : "-") +
                           " (" + std::to_string(r.old_view.valid) + ") → " +
                           (r.new_view.valid ? Signed(r.new_view.goal_difference.mean, 2) : "-") +
                           " (" + std::to_string(r.new_view.valid) + ")";
    const std::string wr = Fixed(r.old_view.win_rate, 2) + " → " + Fixed(r.new_view.win_rate, 2);
    const std::string mark = r.regressed ? "REGRESSION" : "";
    if (md) {
      o << "| " << r.team << " | " << r.opponent << " | "
        << Signed(r.old_view.goal_difference.mean, 2) << " (" << r.old_view.valid << ") | "
        << Signed(r.new_view.goal_difference.mean, 2) << " (" << r.new_view.valid << ") | "
        << change(r.old_view, r.new_view, d.goal_diff_change, 2) << " | "
        << PValue(d.goal_diff_test) << " | " << Fixed(r.old_view.win_rate, 2) << " | "
        << Fixed(r.new_view.win_rate, 2) << " | "
        << change(r.old_view, r.new_view, d.win_rate_change, 2) << " | " << PValue(d.win_rate_test)
        << " | " << (r.regressed ? "**REGRESSION**" : "") << " |\n";
    } else {
      o << Pad(r.team, 14) << Pad(r.opponent, 14) << Pad(gd, 26)
        << Pad(change(r.old_view, r.new_view, d.goal_diff_change, 2), 8)
        << Pad(PValue(d.goal_diff_test), 8) << Pad(wr, 20)
        << Pad(change(r.old_view, r.new_view, d.win_rate_change, 2), 8)
        << Pad(PValue(d.win_rate_test), 8) << mark << "\n";
    }
  }
  o << (md ? "\n" : "")
    << (regressions == 0 ? "no regression" : std::to_string(regressions) + " regression(s)")
    << " at alpha " << Fixed(alpha, 3)
    << " (a drop in mean goal difference, Welch's two-sided t-test, or in win rate, two-proportion "
       "z-test)\n";
  return o.str();
}

int ReportCompare(client::ApiClient& api, const CompareFlags& flags, std::ostream& out,
                  std::ostream& err) {
  if (flags.batch.empty() || flags.against.empty()) {
    err << "kickoff report compare: --batch and --against are required\n";
    return 2;
  }
  if (!(flags.alpha > 0 && flags.alpha < 1)) {
    err << "kickoff report compare: --alpha must be between 0 and 1\n";
    return 2;
  }
  Result<FetchedBatch> nb = FetchBatch(api, flags.batch);
  if (!nb.ok()) {
    return ApiFailure(err, "kickoff report compare: batch " + flags.batch, nb.status());
  }
  Result<FetchedBatch> ob = FetchBatch(api, flags.against);
  if (!ob.ok()) {
    return ApiFailure(err, "kickoff report compare: batch " + flags.against, ob.status());
  }
  std::vector<std::pair<std::string, std::string>> pairings;
  for (const MatchupSpec& m : nb->spec.matchups) {
    pairings.emplace_back(m.left, m.right);
  }
  auto rows =
      ComparePairings(pairings, RecordsOf(ob->results), RecordsOf(nb->results), flags.alpha);
  if (rows.empty()) {
    err << "kickoff report compare: batches " << flags.batch << " and " << flags.against
        << " have no pairing in common\n";
    return 2;
  }
  auto text = FormatCompare(rows,
                            "Batch " + flags.batch + " (" + nb->status.name + ") against batch " +
                                flags.against + " (" + ob->status.name + ")",
                            flags.alpha, flags.format);
  if (!text.ok()) {
    err << "kickoff report compare: " << text.status().message() << "\n";
    return 2;
  }
  out << *text;
  for (const auto& r : rows) {
    if (r.regressed) {
      return 3;
    }
  }
  return 0;
}

}  // namespace kickoff::cli
