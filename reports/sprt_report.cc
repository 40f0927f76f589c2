#include "reports/sprt_report.h"

#include "core/exit_code.h"
#include "core/printable.h"
#include "reports/batch_views.h"
#include "reports/null_report.h"

namespace kickoff::reports {
namespace {

using nlohmann::json;

std::string Interval(const msg::SequentialView::Estimate& e, int decimals) {
  return Signed(e.value, decimals) + " [" + Signed(e.low, decimals) + ", " +
         Signed(e.high, decimals) + "]";
}

// The unit scores' names, lowest first.
std::vector<std::string> BinNames(size_t bins) {
  if (bins == 5) {
    return {"LL", "LD", "DD+WL", "WD", "WW"};
  }
  return {"L", "D", "W"};
}

std::string Hypotheses(const msg::SequentialView& v) {
  if (v.test == "head_to_head") {
    return "H0: Elo " + Signed(v.h0, 1) + ", H1: Elo " + Signed(v.h1, 1) + " (" + v.elo_model + ")";
  }
  return "H0: " + Signed(v.h0, 2) + ", H1: " + Signed(v.h1, 2) + " goals of difference per match";
}

std::string Decision(const msg::SequentialView& v) {
  if (v.verdict.empty()) {
    return "none yet";
  }
  if (v.verdict == "inconclusive") {
    return "inconclusive (no bound reached)";
  }
  return v.verdict + " accepted on " + std::to_string(v.decision_units.value_or(0)) +
         " units (LLR " + Fixed(v.decision_llr.value_or(0), 2) + ")";
}

View DesignView(const msg::BatchStatus& b, const msg::SequentialView& v) {
  View view{{"", ""}, {}};
  auto row = [&](std::string k, std::string val) { view.rows.push_back({k, val}); };
  row("test", v.test + " (" + v.model + " model)");
  row("hypotheses", Hypotheses(v));
  row("error rates", "alpha " + Fixed(v.alpha, 3) + ", beta " + Fixed(v.beta, 3));
  row("LLR", Fixed(v.llr, 2) + " in [" + Fixed(v.lower, 2) + ", " + Fixed(v.upper, 2) + "]");
  row("units", std::to_string(v.units) + " of " + std::to_string(v.units_planned));
  row("matches", std::to_string(v.matches_counted) + " in units, " +
                     std::to_string(v.matches_completed.value_or(b.matches.done)) + " played of " +
                     std::to_string(v.matches_planned) + " planned");
  row("decision", Decision(v));
  row("matches saved", std::to_string(b.matches.not_needed) + " of " +
                           std::to_string(v.matches_planned) + " (never played)");
  return view;
}

View EstimateView(const msg::SequentialView& v) {
  if (v.test != "head_to_head") {
    return {{"goal difference change per match (95%)"}, {{Interval(v.goals, 2)}}};
  }
  View view{{"W-D-L in units"}, {{}}};
  view.rows[0].push_back(std::to_string(v.wins) + "-" + std::to_string(v.draws) + "-" +
                         std::to_string(v.losses));
  const std::vector<std::string> names = BinNames(v.counts.size());
  for (size_t i = 0; i < v.counts.size(); ++i) {
    view.headers.push_back(names[i]);
    view.rows[0].push_back(std::to_string(v.counts[i]));
  }
  for (auto [header, cell] :
       {std::pair{"Elo (95%)", Interval(v.elo, 1)}, std::pair{"nElo (95%)", Interval(v.nelo, 1)},
        std::pair{"LOS", Fixed(100 * v.los, 1) + "%"}}) {
    view.headers.push_back(header);
    view.rows[0].push_back(cell);
  }
  return view;
}

// One row of every figure, for csv and json.
Data DataOf(const msg::BatchStatus& b, const msg::SequentialView& v) {
  Data d;
  d.keys = {"batch",
            "test",
            "model",
            "h0",
            "h1",
            "alpha",
            "beta",
            "llr",
            "lower",
            "upper",
            "units",
            "units_planned",
            "matches_counted",
            "matches_planned",
            "matches_played",
            "matches_saved",
            "verdict",
            "decision_llr",
            "decision_units",
            "decision_matches",
            "wins",
            "draws",
            "losses",
            "counts",
            "elo",
            "elo_low",
            "elo_high",
            "nelo",
            "nelo_low",
            "nelo_high",
            "los",
            "goals",
            "goals_low",
            "goals_high"};
  auto opt = [](const auto& o) { return o ? json(*o) : json(nullptr); };
  const bool h2h = v.test == "head_to_head";
  auto h2h_only = [&](double x) { return h2h ? json(x) : json(nullptr); };
  auto goals_only = [&](double x) { return h2h ? json(nullptr) : json(x); };
  d.rows.push_back({b.id,
                    v.test,
                    v.model,
                    v.h0,
                    v.h1,
                    v.alpha,
                    v.beta,
                    v.llr,
                    v.lower,
                    v.upper,
                    v.units,
                    v.units_planned,
                    v.matches_counted,
                    v.matches_planned,
                    v.matches_completed.value_or(b.matches.done),
                    b.matches.not_needed,
                    v.verdict.empty() ? json(nullptr) : json(v.verdict),
                    opt(v.decision_llr),
                    opt(v.decision_units),
                    opt(v.decision_matches),
                    h2h ? json(v.wins) : json(nullptr),
                    h2h ? json(v.draws) : json(nullptr),
                    h2h ? json(v.losses) : json(nullptr),
                    h2h ? json(v.counts) : json(nullptr),
                    h2h_only(v.elo.value),
                    h2h_only(v.elo.low),
                    h2h_only(v.elo.high),
                    h2h_only(v.nelo.value),
                    h2h_only(v.nelo.low),
                    h2h_only(v.nelo.high),
                    h2h_only(v.los),
                    goals_only(v.goals.value),
                    goals_only(v.goals.low),
                    goals_only(v.goals.high)});
  return d;
}

}  // namespace

int ExitCodeOfVerdict(const msg::SequentialView& test) {
  if (test.verdict == "H1") {
    return kExitOk;
  }
  return test.verdict == "H0" ? kExitH0 : kExitNoDecision;
}

Report SprtReport(const msg::BatchStatus& b) {
  const msg::SequentialView& v = *b.sequential;
  Report r;
  r.title = "Sequential test of batch " + std::to_string(b.id) + " (" + b.name +
            "): " + v.candidate + " (candidate) against " + v.baseline + " (baseline)";
  r.views = {DesignView(b, v), EstimateView(v)};
  r.notes = {SequentialLine(v)};
  if (v.test == "head_to_head") {
    r.notes.push_back("Units: " +
                      std::string(v.model == "pentanomial"
                                      ? "pairs of matches with the sides swapped (pair score 0 to "
                                        "2, as fishtest counts them)"
                                      : "single matches (win 1, draw 0.5, loss 0)") +
                      ". Elo from the mean score with a 95% normal interval; a test stopped early "
                      "overstates it somewhat.");
  } else {
    r.notes.push_back(
        "Units: one round of one common opponent for both teams, valued at the candidate's goal "
        "difference minus the baseline's; GSPRT on the normal model, variance unknown.");
  }
  r.data = DataOf(b, v);
  r.meta = {{"candidate", v.candidate}, {"baseline", v.baseline}};
  return r;
}

int ReportSprt(client::CoordinatorApi& api, const std::string& batch, const std::string& format,
               std::ostream& out, std::ostream& err) {
  const Result<Format> f = ParseFormat(format);
  if (!f.ok()) {
    err << "kickoff report sprt: " << Printable(f.status().message()) << "\n";
    return kExitBadInput;
  }
  Result<msg::BatchStatus> b = api.Batch(batch);
  if (!b.ok()) {
    err << "kickoff report sprt: batch " << Printable(batch) << ": "
        << PrintableLines(b.status().message()) << "\n";
    return ExitCodeFor(b.status());
  }
  if (!b->sequential) {
    err << "kickoff report sprt: batch " << Printable(batch)
        << " has no sequential test (no \"sequential\" section in its spec)\n";
    return kExitBadInput;
  }
  Report report = SprtReport(*b);
  // The setup's last null test: how far its figures can be trusted.
  const Result<std::optional<NullTestMention>> null_test = LastNullTest(
      api, *b, {{"candidate", b->sequential->candidate}, {"baseline", b->sequential->baseline}});
  if (null_test.ok()) {
    report.notes.push_back(NullTestMentionLine(*b, *null_test));
    report.meta["null_test"] = NullTestMentionJson(*null_test);
  } else {
    report.notes.push_back("Null test of this setup: not looked up (" +
                           null_test.status().message() + ").");
    report.meta["null_test"] = nullptr;
  }
  out << Render(report, *f);
  return ExitCodeOfVerdict(*b->sequential);
}

}  // namespace kickoff::reports
