#include "core/match_spec.h"

#include "core/strict_json.h"

namespace kickoff {

using nlohmann::json;

json MatchSpec::ToJson() const {
  return {{"index", index}, {"matchup", matchup}, {"round", round}, {"swapped", swapped},
          {"left", left},   {"right", right},     {"seed", seed}};
}

Result<MatchSpec> MatchSpec::FromJson(const json& j) {
  Diagnostics diag("match spec");
  MatchSpec m;
  ObjectReader r(j, "", diag);
  r.Int("index", &m.index, true);
  r.Int("matchup", &m.matchup, true);
  r.Int("round", &m.round, true);
  r.Bool("swapped", &m.swapped, true);
  r.String("left", &m.left, true);
  r.String("right", &m.right, true);
  int64_t seed = 0;
  if (r.Int("seed", &seed, true)) {
    m.seed = static_cast<uint64_t>(seed);
  }
  r.Finish();
  if (!diag.empty()) {
    return diag.ToStatus();
  }
  return m;
}

uint64_t MatchSeed(uint64_t batch_seed, int64_t index) {
  // SplitMix64 of the pair: neighbouring indices get unrelated seeds.
  uint64_t z = batch_seed * 0x9E3779B97F4A7C15ULL + static_cast<uint64_t>(index) + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return z % 2147483647ULL;
}

namespace {

// The balanced interleave of the matchups `which` selects, numbered from first_index.
void ExpandPhase(const BatchSpec& spec, bool after_training, int64_t first_index, std::vector<MatchSpec>* out) {
  const size_t n = spec.matchups.size();
  int64_t total = 0;
  for (const auto& m : spec.matchups) {
    total += m.after_training == after_training ? m.MatchCount() : 0;
  }
  std::vector<int64_t> emitted(n, 0);
  for (int64_t k = 0; k < total; ++k) {
    // Pick the matchup furthest behind its share of the first k+1 matches:
    // maximise (k+1) * count_m / total - emitted_m, compared exactly in
    // integers; ties go to the earlier matchup.
    size_t best = n;
    int64_t best_deficit = 0;
    for (size_t m = 0; m < n; ++m) {
      if (spec.matchups[m].after_training != after_training) {
        continue;
      }
      int64_t count = spec.matchups[m].MatchCount();
      if (emitted[m] == count) {
        continue;
      }
      int64_t deficit = (k + 1) * count - emitted[m] * total;  // < 2^41: see kMaxBatchMatches
      if (best == n || deficit > best_deficit) {
        best = m;
        best_deficit = deficit;
      }
    }
    const MatchupSpec& mu = spec.matchups[best];
    MatchSpec ms;
    ms.index = first_index + k;
    ms.matchup = static_cast<int64_t>(best);
    ms.swapped = mu.swap_sides && emitted[best] % 2 == 1;
    ms.round = mu.swap_sides ? emitted[best] / 2 : emitted[best];
    ms.left = ms.swapped ? mu.right : mu.left;
    ms.right = ms.swapped ? mu.left : mu.right;
    ms.seed = MatchSeed(spec.seed, ms.index);
    ++emitted[best];
    out->push_back(std::move(ms));
  }
}

}  // namespace

std::vector<MatchSpec> ExpandBatch(const BatchSpec& spec) {
  std::vector<MatchSpec> out;
  out.reserve(static_cast<size_t>(spec.MatchCount()));
  ExpandPhase(spec, false, 0, &out);
  ExpandPhase(spec, true, static_cast<int64_t>(out.size()), &out);
  return out;
}

}  // namespace kickoff
