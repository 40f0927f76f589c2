// The config parser: strict JSON (duplicate keys, positions), then the same
// document as a matchup batch, a team registry and a server profile, and a
// valid batch expanded into its matches.
#include <cstdint>
#include <string_view>

#include "core/batch_spec.h"
#include "core/match_spec.h"
#include "core/server_spec.h"
#include "core/strict_json.h"
#include "core/team_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto doc = kickoff::ParseStrictJson(text, "fuzz.json");
  if (!doc.ok()) {
    return 0;
  }
  auto batch = kickoff::ParseBatchSpec(*doc, "fuzz.json");
  (void)kickoff::TeamRegistry::Parse(*doc, "fuzz.json", "/");
  (void)kickoff::ParseServerSpec(*doc, "fuzz.json");
  if (batch.ok()) {
    int64_t total = 0;
    for (const auto& m : batch->matchups) {
      total += m.rounds;
    }
    if (total <= 10000) {  // the expansion is linear in the matches; keep each run short
      (void)kickoff::ExpandBatch(*batch);
    }
  }
  return 0;
}
