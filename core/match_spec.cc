#include "core/match_spec.h"

#include <deque>
#include <map>

#include "core/strict_json.h"

namespace kickoff {

using nlohmann::json;

json MatchSpec::ToJson() const {
  return {{"index", index}, {"matchup", matchup}, {"round", round}, {"swapped", swapped},
          {"left", left},   {"right", right},     {"seed", seed}};
}

MatchSpec ReadMatchSpec(const json& j, const std::string& pointer, Diagnostics& diag) {
  MatchSpec m;
  ObjectReader r(j, pointer, diag);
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
  return m;
}

Result<MatchSpec> MatchSpec::FromJson(const json& j) {
  Diagnostics diag("match spec");
  MatchSpec m = ReadMatchSpec(j, "", diag);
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

// The balanced interleave of the matchups `which` selects, numbered from
// first_index. Each match goes to the matchup furthest behind its share of
// the first k+1 matches: the largest (k+1) * count_m - emitted_m * total
// (exact in integers, < 2^41: see kMaxBatchMatches), ties to the earlier
// matchup. Among matchups of one count that is the one with the fewest
// matches so far, then the earliest: a queue per distinct count yields it,
// so each match costs one comparison per distinct count, not per matchup.
void ExpandPhase(const BatchSpec& spec, bool after_training, int64_t first_index,
                 std::vector<MatchSpec>* out) {
  struct Group {
    int64_t count;
    std::deque<size_t> queue;  // by (emitted, matchup): round robin
  };
  std::vector<Group> groups;
  std::map<int64_t, size_t> group_of_count;
  int64_t total = 0;
  for (size_t m = 0; m < spec.matchups.size(); ++m) {
    const MatchupSpec& mu = spec.matchups[m];
    if (mu.after_training != after_training || mu.MatchCount() == 0) {
      continue;
    }
    total += mu.MatchCount();
    auto [it, added] = group_of_count.emplace(mu.MatchCount(), groups.size());
    if (added) {
      groups.push_back({mu.MatchCount(), {}});
    }
    groups[it->second].queue.push_back(m);
  }
  std::vector<int64_t> emitted(spec.matchups.size(), 0);
  for (int64_t k = 0; k < total; ++k) {
    Group* best = nullptr;
    int64_t best_deficit = 0;
    for (Group& g : groups) {
      if (g.queue.empty()) {
        continue;
      }
      const size_t m = g.queue.front();
      const int64_t deficit = (k + 1) * g.count - emitted[m] * total;
      if (best == nullptr || deficit > best_deficit ||
          (deficit == best_deficit && m < best->queue.front())) {
        best = &g;
        best_deficit = deficit;
      }
    }
    const size_t m = best->queue.front();
    best->queue.pop_front();
    const MatchupSpec& mu = spec.matchups[m];
    MatchSpec ms;
    ms.index = first_index + k;
    ms.matchup = static_cast<int64_t>(m);
    ms.swapped = mu.swap_sides && emitted[m] % 2 == 1;
    ms.round = mu.swap_sides ? emitted[m] / 2 : emitted[m];
    ms.left = ms.swapped ? mu.right : mu.left;
    ms.right = ms.swapped ? mu.left : mu.right;
    ms.seed = MatchSeed(spec.seed, ms.index);
    if (++emitted[m] < best->count) {
      best->queue.push_back(m);
    }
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
