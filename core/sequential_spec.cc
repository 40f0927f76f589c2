#include "core/sequential_spec.h"

#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "core/batch_spec.h"
#include "core/names.h"

namespace kickoff {
namespace {

using nlohmann::json;

constexpr const char* kAt = "/sequential";

void ReadErrorRate(ObjectReader& r, const char* key, double* out, Diagnostics& diag) {
  if (r.Number(key, out, false) && !(*out > 0 && *out < 0.5)) {
    diag.Add(r.PointerOf(key), "must be a probability above 0 and below 0.5");
  }
}

void ReadBoundPair(ObjectReader& r, const char* k0, const char* k1, double limit, double* v0,
                   double* v1, Diagnostics& diag) {
  const bool has0 = r.Number(k0, v0, true);
  const bool has1 = r.Number(k1, v1, true);
  for (auto [key, v, has] : {std::tuple{k0, v0, has0}, std::tuple{k1, v1, has1}}) {
    if (has && !(std::abs(*v) <= limit)) {
      diag.Add(r.PointerOf(key), "must be between -" + std::to_string(static_cast<int>(limit)) +
                                     " and " + std::to_string(static_cast<int>(limit)));
    }
  }
  if (has0 && has1 && !(*v0 < *v1)) {
    diag.Add(r.PointerOf(k1), std::string("must be above ") + k0 + " (H1 is the better case)");
  }
}

bool Involves(const MatchupSpec& m, const std::string& team) {
  return m.left == team || m.right == team;
}

const std::string& OtherTeam(const MatchupSpec& m, const std::string& team) {
  return m.left == team ? m.right : m.left;
}

// Whether matchup m is in the phase the test covers.
bool InPhase(const SequentialSpec& s, const MatchupSpec& m) {
  return m.after_training == s.after_training;
}

// What a "not played" error adds when the other phase has the matchups.
std::string PhaseHint(const SequentialSpec& s) {
  return s.after_training ? " after training (the test has \"after_training\": true)"
                          : " before training (matchups after training are in the test only "
                            "with \"after_training\": true)";
}

void LayoutHeadToHead(const BatchSpec& spec, Diagnostics& diag, SequentialLayout& out) {
  const SequentialSpec& s = *spec.sequential;
  for (size_t i = 0; i < spec.matchups.size(); ++i) {
    const MatchupSpec& m = spec.matchups[i];
    if (!InPhase(s, m) || !Involves(m, s.candidate) || !Involves(m, s.baseline)) {
      continue;
    }
    const int64_t index = static_cast<int64_t>(i);
    if (!out.parts.empty() && m.swap_sides != out.pairs) {
      diag.Add(JsonPointerAppend("/matchups", i),
               "swap_sides differs from the test's first matchup: a head-to-head test counts "
               "either pairs or single matches");
    }
    if (out.parts.empty()) {
      out.pairs = m.swap_sides;
    }
    out.parts.push_back({s.baseline, index, -1});
    out.units += m.rounds;
    out.matches += m.MatchCount();
  }
  out.matches_per_unit = out.pairs ? 2 : 1;
  if (out.parts.empty()) {
    diag.Add(kAt, "no matchup plays " + s.candidate + " against " + s.baseline + PhaseHint(s));
  }
}

void LayoutCommonOpponents(const BatchSpec& spec, Diagnostics& diag, SequentialLayout& out) {
  const SequentialSpec& s = *spec.sequential;
  // Per opponent, the candidate's and the baseline's matchups against it.
  std::map<std::string, std::pair<std::vector<int64_t>, std::vector<int64_t>>> by_opponent;
  for (size_t i = 0; i < spec.matchups.size(); ++i) {
    const MatchupSpec& m = spec.matchups[i];
    const bool cand = Involves(m, s.candidate);
    const bool base = Involves(m, s.baseline);
    if (cand == base || !InPhase(s, m)) {
      continue;  // neither, the two against each other, or the other phase
    }
    auto& entry = by_opponent[OtherTeam(m, cand ? s.candidate : s.baseline)];
    (cand ? entry.first : entry.second).push_back(static_cast<int64_t>(i));
  }
  for (const auto& [opponent, sides] : by_opponent) {
    const auto& [cand, base] = sides;
    if (cand.size() != 1 || base.size() != 1) {
      diag.Add(kAt, "opponent " + opponent + " must play the candidate in one matchup and the " +
                        "baseline in one (it plays them in " + std::to_string(cand.size()) +
                        " and " + std::to_string(base.size()) + ")");
      continue;
    }
    const MatchupSpec& mc = spec.matchups[static_cast<size_t>(cand[0])];
    const MatchupSpec& mb = spec.matchups[static_cast<size_t>(base[0])];
    if (mc.rounds != mb.rounds || mc.swap_sides != mb.swap_sides) {
      diag.Add(JsonPointerAppend("/matchups", static_cast<size_t>(base[0])),
               "must have the rounds and swap_sides of /matchups/" + std::to_string(cand[0]) +
                   " (the candidate's matchup against " + opponent + ")");
      continue;
    }
    if (!out.parts.empty() && mc.swap_sides != out.pairs) {
      diag.Add(JsonPointerAppend("/matchups", static_cast<size_t>(cand[0])),
               "swap_sides differs from the other opponents' matchups: a unit is the same "
               "number of matches against every opponent");
      continue;
    }
    out.parts.push_back({opponent, cand[0], base[0]});
    out.units += mc.rounds;
    out.matches += mc.MatchCount() + mb.MatchCount();
    out.matches_per_unit = mc.swap_sides ? 4 : 2;
    out.pairs = mc.swap_sides;
  }
  if (out.parts.empty()) {
    diag.Add(kAt, "no opponent plays both " + s.candidate + " and " + s.baseline + PhaseHint(s));
  }
}

}  // namespace

std::string_view Name(SequentialTest t) {
  return t == SequentialTest::kHeadToHead ? "head_to_head" : "common_opponents";
}

json SequentialSpec::ToJson() const {
  json j = {{"test", std::string(Name(test))},
            {"candidate", candidate},
            {"baseline", baseline},
            {"alpha", alpha},
            {"beta", beta}};
  if (test == SequentialTest::kHeadToHead) {
    j["elo0"] = elo0;
    j["elo1"] = elo1;
    j["elo_model"] = std::string(Name(elo_model));
  } else {
    j["goals0"] = goals0;
    j["goals1"] = goals1;
  }
  if (after_training) {
    j["after_training"] = true;  // absent when false: older batches' stored specs read the same
  }
  return j;
}

SequentialSpec ReadSequential(const json& section, Diagnostics& diag) {
  ObjectReader r(section, kAt, diag);
  SequentialSpec s;
  std::string test;
  if (r.String("test", &test, true)) {
    if (test == "head_to_head") {
      s.test = SequentialTest::kHeadToHead;
    } else if (test == "common_opponents") {
      s.test = SequentialTest::kCommonOpponents;
    } else {
      diag.Add(r.PointerOf("test"),
               "unknown test \"" + test + "\" (head_to_head or common_opponents)");
    }
  }
  for (auto [key, out] : {std::pair{"candidate", &s.candidate}, {"baseline", &s.baseline}}) {
    if (r.String(key, out, true) && !IsValidConfigName(*out)) {
      diag.Add(r.PointerOf(key), "must be 1-64 characters of [A-Za-z0-9_.-]");
    }
  }
  if (!s.candidate.empty() && s.candidate == s.baseline) {
    diag.Add(r.PointerOf("baseline"), "must differ from the candidate");
  }
  ReadErrorRate(r, "alpha", &s.alpha, diag);
  ReadErrorRate(r, "beta", &s.beta, diag);
  r.Bool("after_training", &s.after_training, false);
  if (s.test == SequentialTest::kHeadToHead) {
    ReadBoundPair(r, "elo0", "elo1", kMaxSequentialElo, &s.elo0, &s.elo1, diag);
    std::string model;
    if (r.String("elo_model", &model, false)) {
      if (std::optional<EloModel> m = ParseEloModel(model)) {
        s.elo_model = *m;
      } else {
        diag.Add(r.PointerOf("elo_model"),
                 "unknown Elo model \"" + model + "\" (logistic or normalized)");
      }
    }
  } else {
    ReadBoundPair(r, "goals0", "goals1", kMaxSequentialGoals, &s.goals0, &s.goals1, diag);
  }
  r.Finish();
  return s;
}

int64_t SequentialLayout::PartOf(int64_t matchup) const {
  for (size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].candidate == matchup || parts[i].baseline == matchup) {
      return static_cast<int64_t>(i);
    }
  }
  return -1;
}

SequentialLayout LayoutSequential(const BatchSpec& spec, Diagnostics& diag) {
  SequentialLayout out;
  if (!spec.sequential) {
    return out;
  }
  const std::set<std::string> playing = [&] {
    std::set<std::string> teams;
    for (const MatchupSpec& m : spec.matchups) {
      teams.insert(m.left);
      teams.insert(m.right);
    }
    return teams;
  }();
  bool known = true;
  for (auto [key, team] : {std::pair{"candidate", &spec.sequential->candidate},
                           {"baseline", &spec.sequential->baseline}}) {
    if (!team->empty() && playing.count(*team) == 0) {
      diag.Add(std::string(kAt) + "/" + key,
               "team \"" + *team + "\" plays in none of the matchups");
      known = false;
    }
  }
  if (!known || spec.sequential->candidate.empty() || spec.sequential->baseline.empty()) {
    return out;
  }
  if (spec.sequential->test == SequentialTest::kHeadToHead) {
    LayoutHeadToHead(spec, diag, out);
  } else {
    LayoutCommonOpponents(spec, diag, out);
  }
  return out;
}

}  // namespace kickoff
