#include "reports/null_report.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/exit_code.h"
#include "core/match_spec.h"
#include "core/printable.h"

namespace kickoff::reports {
namespace {

using analysis::NullTestFigures;
using analysis::NullVerdict;
using nlohmann::json;

double Points(int64_t own, int64_t other) { return own > other ? 1 : own == other ? 0.5 : 0; }

std::string Percent(const analysis::MeanInterval& m) {
  return Fixed(100 * m.mean, 1) + "% [" + Fixed(100 * m.low, 1) + ", " + Fixed(100 * m.high, 1) +
         "]";
}

std::string Shares(const NullTestFigures& f) {
  return "first-listed " + Percent(f.first) + ", left side " + Percent(f.left);
}

std::string Wdl(const NullTestFigures& f) {
  return std::to_string(f.wins) + "-" + std::to_string(f.draws) + "-" + std::to_string(f.losses);
}

std::string EloCell(const NullTestFigures& f) {
  // No "-0.0" for an Elo that rounds to nothing.
  auto elo = [](double x) { return Signed(std::abs(x) < 0.05 ? 0.0 : x, 1); };
  return elo(f.elo.elo) + " [" + elo(f.elo.elo_low) + ", " + elo(f.elo.elo_high) + "]";
}

std::string CorrelationCell(const NullTestFigures& f) {
  if (!f.within_pair.Defined()) {
    return "-";
  }
  return Signed(f.within_pair.R(), 2) + " (" + Fixed(f.within_pair.P(), 2) + ")";
}

std::string UtcTime(int64_t ms) {
  const time_t t = static_cast<time_t>(ms / 1000);
  struct tm tm {};
  char buf[32] = "";
  if (gmtime_r(&t, &tm) != nullptr) {
    strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  }
  return buf;
}

// The figures as data: a row per matchup, and one over all.
std::vector<json> DataRow(const std::string& first, const std::string& second,
                          const NullTestFigures& f) {
  const auto& c = f.pentanomial;
  return {first,
          second,
          f.pairs,
          2 * f.pairs,
          f.wins,
          f.draws,
          f.losses,
          c[0],
          c[1],
          c[2],
          c[3],
          c[4],
          f.first.mean,
          f.first.low,
          f.first.high,
          f.left.mean,
          f.left.low,
          f.left.high,
          f.elo.elo,
          f.elo.elo_low,
          f.elo.elo_high,
          f.within_pair.Defined() ? json(f.within_pair.R()) : json(nullptr),
          f.within_pair.Defined() ? json(f.within_pair.P()) : json(nullptr),
          f.first_outside,
          f.left_outside};
}
const char* const kDataKeys[] = {"first",
                                 "second",
                                 "pairs",
                                 "matches",
                                 "wins",
                                 "draws",
                                 "losses",
                                 "ll",
                                 "ld",
                                 "dd_wl",
                                 "wd",
                                 "ww",
                                 "first_points",
                                 "first_low",
                                 "first_high",
                                 "left_points",
                                 "left_low",
                                 "left_high",
                                 "elo",
                                 "elo_low",
                                 "elo_high",
                                 "pair_correlation",
                                 "pair_correlation_p",
                                 "first_outside",
                                 "left_outside"};

std::vector<std::string> ViewRow(const std::string& name, const NullTestFigures& f) {
  return {name,       std::to_string(f.pairs), std::to_string(2 * f.pairs),
          Wdl(f),     Percent(f.first),        Percent(f.left),
          EloCell(f), CorrelationCell(f)};
}

std::string VerdictName(const msg::BatchStatus& b, const NullTestResult& r) {
  if (b.state == "running") {
    return "running";
  }
  switch (r.all.verdict) {
    case NullVerdict::kFair:
      return "fair";
    case NullVerdict::kBiased:
      return "biased";
    case NullVerdict::kTooFew:
      break;
  }
  return "too_few";
}

}  // namespace

NullTestResult NullTestOfBatch(const BatchSpec& spec, const msg::BatchResults& results) {
  const std::vector<MatchSpec> matches = ExpandBatch(spec);
  // (matchup, round) -> the first-listed team's points when left / right.
  std::map<std::pair<int64_t, int64_t>, std::pair<std::optional<double>, std::optional<double>>>
      rounds;
  int64_t played = 0;
  for (const msg::MatchRow& row : results.matches) {
    if (row.outcome.value_or("") != "completed" || !row.left_score || !row.right_score ||
        row.index < 0 || row.index >= static_cast<int64_t>(matches.size())) {
      continue;
    }
    const MatchSpec& m = matches[static_cast<size_t>(row.index)];
    if (row.left != m.left || row.right != m.right) {
      continue;  // not the match the spec puts at this index
    }
    ++played;
    auto& pair = rounds[{m.matchup, m.round}];
    const double left_points = Points(*row.left_score, *row.right_score);
    (m.swapped ? pair.second : pair.first) = m.swapped ? 1 - left_points : left_points;
  }
  std::vector<std::vector<analysis::PairPoints>> per_matchup(spec.matchups.size());
  std::vector<analysis::PairPoints> all;
  for (const auto& [key, pair] : rounds) {
    if (pair.first && pair.second) {
      per_matchup[static_cast<size_t>(key.first)].push_back({*pair.first, *pair.second});
      all.push_back({*pair.first, *pair.second});
    }
  }
  NullTestResult r;
  for (size_t i = 0; i < spec.matchups.size(); ++i) {
    r.matchups.push_back(
        {spec.matchups[i].left, spec.matchups[i].right, analysis::NullTestOf(per_matchup[i])});
  }
  r.all = analysis::NullTestOf(all);
  r.left_out = played - 2 * r.all.pairs;
  return r;
}

std::string NullVerdictLine(const msg::BatchStatus& b, const NullTestResult& r) {
  const NullTestFigures& f = r.all;
  const std::string figures = " (" + Shares(f) + ")";
  if (b.state == "running") {
    return "no verdict yet: the batch is still running (so far " + std::to_string(f.pairs) +
           " complete pairs" + (f.pairs > 0 ? ";" + figures.substr(1, figures.size() - 2) : "") +
           ")";
  }
  if (f.verdict == NullVerdict::kTooFew) {
    return "no verdict: " + std::to_string(f.pairs) + " complete pairs, a null test needs " +
           std::to_string(analysis::kNullTestMinPairs);
  }
  if (f.verdict == NullVerdict::kFair) {
    return "no bias at the 99% level" + figures;
  }
  std::string which;
  if (f.first_outside) {
    which = "the first-listed team's points " + Percent(f.first);
  }
  if (f.left_outside) {
    which +=
        std::string(which.empty() ? "" : " and ") + "the left side's points " + Percent(f.left);
  }
  return "biased at the 99% level: " + which + " leave out 50%";
}

int ExitCodeOfNullTest(const msg::BatchStatus& b, const NullTestResult& r) {
  const std::string v = VerdictName(b, r);
  return v == "fair" ? kExitOk : v == "biased" ? kExitBiased : kExitNoVerdict;
}

Report NullReport(const msg::BatchStatus& b, const NullTestResult& r) {
  Report rep;
  rep.title = "Null test of batch " + std::to_string(b.id) + " (" + b.name +
              "): each team against itself under another name, in pairs with the sides swapped";
  View view{{"matchup", "pairs", "matches", "W-D-L", "first-listed points (99%)",
             "left side points (99%)", "Elo (95%)", "r in pair (p)"},
            {}};
  rep.data.keys.assign(std::begin(kDataKeys), std::end(kDataKeys));
  for (const NullTestMatchup& m : r.matchups) {
    view.rows.push_back(ViewRow(m.first + " vs " + m.second, m.figures));
    rep.data.rows.push_back(DataRow(m.first, m.second, m.figures));
  }
  if (r.matchups.size() > 1) {
    view.rows.push_back(ViewRow("all", r.all));
    rep.data.rows.push_back(DataRow("", "", r.all));  // the row over all: no teams
  }
  rep.views.push_back(std::move(view));
  rep.notes = {
      "verdict: " + NullVerdictLine(b, r),
      "Counted: the pairs whose two matches completed (" + std::to_string(r.left_out) +
          " other matches left out). W-D-L and Elo are the first-listed team's; points are shares "
          "of the pairs' points with 99% normal intervals from the pairs' sample variance (a fair "
          "setup has 50% in both); r: the correlation of the first-listed team's two results in "
          "a pair.",
      "The verdict is on all pairs together; exit 0 no bias, 5 biased, 4 no verdict."};
  rep.meta = {{"batch", b.id},
              {"verdict", VerdictName(b, r)},
              {"verdict_line", NullVerdictLine(b, r)},
              {"level", analysis::kNullTestLevel},
              {"left_out", r.left_out}};
  return rep;
}

int ReportNull(client::CoordinatorApi& api, const std::string& batch, const std::string& format,
               std::ostream& out, std::ostream& err) {
  const Result<Format> f = ParseFormat(format);
  if (!f.ok()) {
    err << "kickoff report null: " << Printable(f.status().message()) << "\n";
    return kExitBadInput;
  }
  auto fail = [&](const Status& s) {
    err << "kickoff report null: batch " << Printable(batch) << ": " << PrintableLines(s.message())
        << "\n";
    return ExitCodeFor(s);
  };
  Result<msg::BatchStatus> b = api.Batch(batch);
  if (!b.ok()) {
    return fail(b.status());
  }
  Result<BatchSpec> spec = ParseBatchSpec(b->spec, "the batch's spec");
  if (!spec.ok()) {
    return fail(spec.status());
  }
  if (!spec->null_test) {
    err << "kickoff report null: batch " << Printable(batch)
        << " is not a null test (its spec has no \"null_test\": true)\n";
    return kExitBadInput;
  }
  Result<msg::BatchResults> results = api.Results(batch);
  if (!results.ok()) {
    return fail(results.status());
  }
  const NullTestResult r = NullTestOfBatch(*spec, *results);
  out << Render(NullReport(*b, r), *f);
  return ExitCodeOfNullTest(*b, r);
}

namespace {

// What of `of`'s setup the null test `b` shares: "" when not its server.
std::string Criterion(const msg::BatchStatus& of, const msg::BatchStatus& b,
                      const std::vector<SetupTeam>& teams, bool* program) {
  *program = false;
  if (!of.setup || !b.setup || of.setup->server_digest != b.setup->server_digest) {
    return "";
  }
  const std::string server = "the same server (profile " + b.setup->server_profile + ")";
  for (const auto& [role, team] : teams) {
    const auto mine = of.setup->programs.find(team);
    if (mine == of.setup->programs.end()) {
      continue;
    }
    for (const auto& [name, digest] : b.setup->programs) {
      if (digest == mine->second) {
        *program = true;
        return server + " and the " + role + "'s program (" + team + ", in the null test as " +
               name + ")";
      }
    }
  }
  return server + ", another team's program";
}

}  // namespace

Result<std::optional<NullTestMention>> LastNullTest(client::CoordinatorApi& api,
                                                    const msg::BatchStatus& of,
                                                    const std::vector<SetupTeam>& teams) {
  if (!of.setup) {
    return std::optional<NullTestMention>();
  }
  KICKOFF_ASSIGN_OR_RETURN(msg::BatchList list, api.Batches(0, std::nullopt));
  std::optional<NullTestMention> with_program, server_only;
  for (const msg::BatchRow& row : list.batches) {
    if (!row.null_test || row.State() != "finished" || row.id == of.id) {
      continue;
    }
    KICKOFF_ASSIGN_OR_RETURN(msg::BatchStatus b, api.Batch(std::to_string(row.id)));
    bool program = false;
    const std::string criterion = Criterion(of, b, teams, &program);
    std::optional<NullTestMention>& slot = program ? with_program : server_only;
    if (criterion.empty() ||
        (slot && slot->batch.finished_at.value_or(0) >= b.finished_at.value_or(0))) {
      continue;
    }
    slot = NullTestMention{std::move(b), criterion, {}};
  }
  std::optional<NullTestMention>& found = with_program ? with_program : server_only;
  if (found) {
    const std::string id = std::to_string(found->batch.id);
    KICKOFF_ASSIGN_OR_RETURN(BatchSpec spec,
                             ParseBatchSpec(found->batch.spec, "the spec of batch " + id));
    KICKOFF_ASSIGN_OR_RETURN(msg::BatchResults results, api.Results(id));
    found->result = NullTestOfBatch(spec, results);
  }
  return found;
}

std::string NullTestMentionLine(const msg::BatchStatus& of,
                                const std::optional<NullTestMention>& found) {
  if (!found) {
    if (!of.setup) {
      return "Null test of this setup: none can be named (the coordinator stores no setup for "
             "this batch).";
    }
    return "Null test of this setup: none found (no finished null test on the same server, "
           "profile " +
           of.setup->server_profile + ").";
  }
  const msg::BatchStatus& b = found->batch;
  return "Null test of this setup: batch " + std::to_string(b.id) + " (" + b.name +
         (b.label ? ", label " + *b.label : "") + "), finished " +
         UtcTime(b.finished_at.value_or(0)) + ", " + std::to_string(2 * found->result.all.pairs) +
         " matches in pairs: " + NullVerdictLine(b, found->result) + "; matched on " +
         found->criterion + ".";
}

json NullTestMentionJson(const std::optional<NullTestMention>& found) {
  if (!found) {
    return nullptr;
  }
  const msg::BatchStatus& b = found->batch;
  const NullTestFigures& f = found->result.all;
  return {{"batch", b.id},
          {"name", b.name},
          {"label", b.label ? json(*b.label) : json(nullptr)},
          {"finished_at", b.finished_at ? json(*b.finished_at) : json(nullptr)},
          {"criterion", found->criterion},
          {"pairs", f.pairs},
          {"matches", 2 * f.pairs},
          {"verdict", VerdictName(b, found->result)},
          {"verdict_line", NullVerdictLine(b, found->result)},
          {"first_points", f.first.mean},
          {"first_low", f.first.low},
          {"first_high", f.first.high},
          {"left_points", f.left.mean},
          {"left_low", f.left.low},
          {"left_high", f.left.high}};
}

}  // namespace kickoff::reports
