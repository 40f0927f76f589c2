#include "reports/report_command.h"

#include <map>

#include "client/routes.h"
#include "core/batch_spec.h"
#include "core/exit_code.h"
#include "core/printable.h"
#include "reports/batch_views.h"
#include "reports/sprt_report.h"

namespace kickoff::reports {

namespace {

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

// A batch: its status, its spec as submitted and its results, each read
// into its type.
struct FetchedBatch {
  msg::BatchStatus status;
  BatchSpec spec;
  msg::BatchResults results;
};

Result<FetchedBatch> FetchBatch(client::CoordinatorApi& api, const std::string& id) {
  FetchedBatch f;
  KICKOFF_ASSIGN_OR_RETURN(f.status, api.Batch(id));
  KICKOFF_ASSIGN_OR_RETURN(f.spec, ParseBatchSpec(f.status.spec, "the batch's spec"));
  KICKOFF_ASSIGN_OR_RETURN(f.results, api.Results(id));
  return f;
}

int ApiFailure(std::ostream& err, const std::string& what, const kickoff::Status& s) {
  err << Printable(what) << ": " << PrintableLines(s.message()) << "\n";
  return ExitCodeFor(s);
}

}  // namespace

std::vector<analysis::MatchRecord> RecordsOf(const msg::BatchResults& results) {
  std::vector<analysis::MatchRecord> out;
  for (const msg::MatchRow& m : results.matches) {
    if (m.state == "not_needed") {
      continue;  // stopped by a sequential test: never played, not left out
    }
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

// The per-team columns of the data of Table 3 and compare.
std::vector<nlohmann::json> ViewData(const analysis::TeamView& v) {
  return {v.valid,
          v.LeftOut(),
          LeftOutText(v),
          v.mean_for,
          v.mean_against,
          v.wins,
          v.draws,
          v.losses,
          v.goal_difference.mean,
          v.goal_difference.sd,
          v.goal_difference.ci95.low,
          v.goal_difference.ci95.high,
          v.win_rate,
          v.win_rate_ci.low,
          v.win_rate_ci.high};
}
const char* const kViewKeys[] = {"valid",        "left_out",         "left_out_outcomes",
                                 "mean_for",     "mean_against",     "wins",
                                 "draws",        "losses",           "goal_diff",
                                 "goal_diff_sd", "goal_diff_ci_low", "goal_diff_ci_high",
                                 "win_rate",     "win_rate_ci_low",  "win_rate_ci_high"};

// The test's statistic, degrees of freedom and p; nulls when there is none.
std::vector<nlohmann::json> TestData(const analysis::TestResult& t) {
  if (!t.valid) {
    return {nullptr, nullptr, nullptr};
  }
  return {t.statistic, t.df, t.p};
}

}  // namespace

Report Table3Report(const analysis::Table3& t, const std::string& title) {
  Report r;
  r.title = title;
  View scores{{"opponent", t.baseline, t.candidate, "goal diff change", "p (Welch)"}, {}};
  View detail{
      {"opponent", "team", "W-D-L", "goal diff [95% CI]", "win rate [95% Wilson]", "left out"}, {}};
  r.data.keys = {"opponent", "team", "role"};
  r.data.keys.insert(r.data.keys.end(), std::begin(kViewKeys), std::end(kViewKeys));
  r.data.keys.insert(r.data.keys.end(), {"goal_diff_change", "welch_t", "welch_df", "p"});
  for (const auto& row : t.rows) {
    const analysis::TestResult& test = row.difference.goal_diff_test;
    scores.rows.push_back({row.opponent, ScoreCell(row.baseline), ScoreCell(row.candidate),
                           test.valid ? Signed(row.difference.goal_diff_change, 2) : "-",
                           PValue(test)});
    for (const auto* v : {&row.baseline, &row.candidate}) {
      const bool candidate = v == &row.candidate;
      detail.rows.push_back({row.opponent, v->team, Wdl(*v), GoalDiffCell(*v), WinRateCell(*v),
                             v->LeftOut() > 0 ? LeftOutText(*v) : "0"});
      std::vector<nlohmann::json> data = {row.opponent, v->team,
                                          candidate ? "candidate" : "baseline"};
      for (auto& x : ViewData(*v)) {
        data.push_back(std::move(x));
      }
      const bool with_test = candidate && test.valid;
      data.push_back(with_test ? nlohmann::json(row.difference.goal_diff_change) : nullptr);
      for (auto& x : with_test ? TestData(test) : TestData({})) {
        data.push_back(std::move(x));
      }
      r.data.rows.push_back(std::move(data));
    }
  }
  r.views = {std::move(scores), std::move(detail)};
  r.notes = {
      "Cells: mean goals for – against per match, from the team's side whichever side it played "
      "(n = valid matches).",
      "Goal difference: mean with a 95% t interval; win rate with a 95% Wilson interval; p: "
      "Welch's two-sided t-test of the candidate's against the baseline's per-match goal "
      "differences.",
      "Left out: matches that did not complete, by outcome."};
  r.meta = {{"baseline", t.baseline},
            {"candidate", t.candidate},
            {"test", "Welch's two-sided t-test on per-match goal differences"}};
  return r;
}

int ReportTable3(client::CoordinatorApi& api, const Table3Flags& flags, std::ostream& out,
                 std::ostream& err) {
  if (flags.batches.empty()) {
    err << "kickoff report table3: --batch is required\n";
    return 2;
  }
  const Result<Format> format = ParseFormat(flags.format);
  if (!format.ok()) {
    err << "kickoff report table3: " << Printable(format.status().message()) << "\n";
    return 2;
  }
  if (flags.baseline.empty() != flags.candidate.empty()) {
    err << "kickoff report table3: give --baseline and --candidate together\n";
    return 2;
  }
  std::vector<analysis::MatchRecord> records;
  std::string baseline = flags.baseline, candidate = flags.candidate, names;
  std::optional<msg::BatchStatus> tested;  // the first batch with a sequential test
  for (const std::string& id : flags.batches) {
    Result<FetchedBatch> b = FetchBatch(api, id);
    if (!b.ok()) {
      return ApiFailure(err, "kickoff report table3: batch " + id, b.status());
    }
    if (b->status.sequential && !tested) {
      tested = b->status;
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
    err << "kickoff report table3: batch " << Printable(flags.batches[0])
        << " has no report section with a baseline and a candidate: give --baseline and "
           "--candidate\n";
    return 2;
  }
  analysis::Table3 t = analysis::BuildTable3(records, baseline, candidate);
  if (t.rows.empty()) {
    err << Printable("kickoff report table3: neither " + baseline + " nor " + candidate +
                     " plays in batch " + names)
        << "\n";
    return 2;
  }
  Report report = Table3Report(t, "Table 3: " + candidate + " (candidate) against " + baseline +
                                      " (baseline); batch " + names);
  if (tested) {
    // The sequential test's figures under the table (text and md), and in
    // the json document; csv keeps the table's rows.
    Report test = SprtReport(*tested);
    report.views.insert(report.views.end(), test.views.begin(), test.views.end());
    report.notes.insert(report.notes.end(), test.notes.begin(), test.notes.end());
    report.meta["sequential"] = tested->sequential->ToJson();
    report.meta["sequential"]["batch"] = tested->id;
  }
  out << Render(report, *format);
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

Report CompareReport(const std::vector<CompareRow>& rows, const std::string& title, double alpha) {
  int regressions = 0;
  Report r;
  r.title = title;
  View view{{"team", "opponent", "goal diff old → new", "change", "p (Welch)", "win rate old → new",
             "change", "p (z)", ""},
            {}};
  r.data.keys = {
      "team",          "opponent",         "old_valid",       "new_valid", "old_goal_diff",
      "new_goal_diff", "goal_diff_change", "welch_t",         "welch_df",  "welch_p",
      "old_win_rate",  "new_win_rate",     "win_rate_change", "z",         "z_p",
      "regressed"};
  auto change = [](const CompareRow& c, double d) {
    return c.old_view.valid == 0 || c.new_view.valid == 0 ? std::string("-") : Signed(d, 2);
  };
  auto mean_gd = [](const analysis::TeamView& v) {
    return (v.valid ? Signed(v.goal_difference.mean, 2) : "-") + " (" + std::to_string(v.valid) +
           ")";
  };
  for (const auto& c : rows) {
    const auto& d = c.difference;
    regressions += c.regressed ? 1 : 0;
    view.rows.push_back({c.team, c.opponent, mean_gd(c.old_view) + " → " + mean_gd(c.new_view),
                         change(c, d.goal_diff_change), PValue(d.goal_diff_test),
                         Fixed(c.old_view.win_rate, 2) + " → " + Fixed(c.new_view.win_rate, 2),
                         change(c, d.win_rate_change), PValue(d.win_rate_test),
                         c.regressed ? "REGRESSION" : ""});
    auto gd = TestData(d.goal_diff_test), wr = TestData(d.win_rate_test);
    r.data.rows.push_back({c.team, c.opponent, c.old_view.valid, c.new_view.valid,
                           c.old_view.goal_difference.mean, c.new_view.goal_difference.mean,
                           d.goal_diff_change, gd[0], gd[1], gd[2], c.old_view.win_rate,
                           c.new_view.win_rate, d.win_rate_change, wr[0], wr[2], c.regressed});
  }
  r.views.push_back(std::move(view));
  r.notes = {(regressions == 0 ? "no regression" : std::to_string(regressions) + " regression(s)") +
             " at alpha " + Fixed(alpha, 3) +
             " (a drop in mean goal difference, Welch's two-sided t-test, or in win rate, "
             "two-proportion z-test)"};
  r.meta = {{"alpha", alpha}, {"regressions", regressions}};
  return r;
}

int ReportCompare(client::CoordinatorApi& api, const CompareFlags& flags, std::ostream& out,
                  std::ostream& err) {
  if (flags.batch.empty() || flags.against.empty()) {
    err << "kickoff report compare: --batch and --against are required\n";
    return 2;
  }
  if (!(flags.alpha > 0 && flags.alpha < 1)) {
    err << "kickoff report compare: --alpha must be between 0 and 1\n";
    return 2;
  }
  const Result<Format> format = ParseFormat(flags.format);
  if (!format.ok()) {
    err << "kickoff report compare: " << Printable(format.status().message()) << "\n";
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
    err << Printable("kickoff report compare: batches " + flags.batch + " and " + flags.against +
                     " have no pairing in common")
        << "\n";
    return 2;
  }
  out << Render(CompareReport(rows,
                              "Batch " + flags.batch + " (" + nb->status.name + ") against batch " +
                                  flags.against + " (" + ob->status.name + ")",
                              flags.alpha),
                *format);
  if (nb->status.sequential) {
    // The new batch's own sequential test decides (its design says how big a
    // change matters, which the tests above do not).
    if (*format == Format::kText || *format == Format::kMarkdown) {
      out << "\nsequential test of batch " << Printable(flags.batch) << ": "
          << SequentialLine(*nb->status.sequential) << "\n";
    }
    return ExitCodeOfVerdict(*nb->status.sequential);
  }
  for (const auto& r : rows) {
    if (r.regressed) {
      return kExitH0;
    }
  }
  return 0;
}

}  // namespace kickoff::reports
