// MatchSpec: one concrete match of a batch, and the expansion of a batch into
// its matches.
//
// ExpandBatch() orders matches so that every prefix of the batch is balanced:
// each matchup has played within one match of its share of the prefix, and,
// with swap_sides, each team has been on the left within one match as often
// as on the right. So a batch stopped half way still answers its question.
#ifndef KICKOFF_CORE_MATCH_SPEC_H_
#define KICKOFF_CORE_MATCH_SPEC_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/batch_spec.h"
#include "core/status.h"
#include "core/strict_json.h"

namespace kickoff {

struct MatchSpec {
  int64_t index = 0;     // position in the batch, 0-based
  int64_t matchup = 0;   // index into BatchSpec::matchups
  int64_t round = 0;     // 0-based round within the matchup
  bool swapped = false;  // true when the matchup's right team plays on the left
  std::string left;      // registry names
  std::string right;
  uint64_t seed = 0;  // drives player::random_seed and the teams' {seed}

  nlohmann::json ToJson() const;
  static Result<MatchSpec> FromJson(const nlohmann::json& j);
  bool operator==(const MatchSpec&) const = default;
};

// Reads a match at pointer, reporting to diag.
MatchSpec ReadMatchSpec(const nlohmann::json& j, const std::string& pointer, Diagnostics& diag);

// The seed of match `index` of a batch seeded with batch_seed: well mixed,
// below 2^31 so that rcssserver takes it as player::random_seed.
uint64_t MatchSeed(uint64_t batch_seed, int64_t index);

// The matches that play from the start come first (balanced among
// themselves), then those of matchups with after_training (balanced among
// themselves, numbered on).
std::vector<MatchSpec> ExpandBatch(const BatchSpec& spec);

}  // namespace kickoff

#endif  // KICKOFF_CORE_MATCH_SPEC_H_
