// BatchSpec: a matchup batch (configs/matchups/*.json), what to play and what
// follows the matches. See README.md "Configs" for the full format.
//
//   {
//     "name": "table3-cyrus2017-vs-cyrus2018",
//     "description": "...",                                    // optional
//     "server": {"profile": "minisim", "options": {...}},      // optional
//     "seed": 2018,                                            // optional (1)
//     "priority": 0,                                           // optional (0), higher runs first
//     "matchups": [{"left": "Cyrus2017", "right": "Helios2017",
//                   "rounds": 25, "swap_sides": true},
//                  {"left": "Cyrus2018", "right": "Helios2017", "rounds": 25,   // after training,
//                   "models": {"Cyrus2018": {"team": "Helios2017", "level": "high"}}}],
//                                                 // with the model trained on Helios2017's passes
//     "limits": {"attempts": 3, "match_seconds": 0, "stall_seconds": 60},   // optional
//     "extract": {"teams": ["Helios2017"], "levels": ["low", "mid", "high"],  // optional
//                 "sampling": ["pass", "possession"]},          // optional ("pass")
//     "train": {"teams": ["Helios2017"], "levels": ["low"],                  // optional
//               "hidden": [256, 64], "epochs": 60, "seed": 1, "max_samples": 50000},
//     "report": {"kind": "table3", "baseline": "Cyrus2017", "candidate": "Cyrus2018"},  // optional
//     "sequential": {"test": "head_to_head", ...},  // optional: see core/sequential_spec.h
//     "null_test": true                              // optional (false): see below
//   }
//
// A matchup plays `rounds` matches, or 2 x `rounds` with swap_sides (one with
// each team on the left per round). Parsing checks the file on its own;
// ValidateBatch() checks it against a team registry.
//
// A null test ("null_test": true) puts a team against itself under another
// name, to check a setup (`kickoff report null`): every matchup plays pairs
// (swap_sides) and gives no team a model, and ValidateBatch requires its
// two teams to run the same program (core/team_spec.h, ProgramOf).
#ifndef KICKOFF_CORE_BATCH_SPEC_H_
#define KICKOFF_CORE_BATCH_SPEC_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/enums.h"
#include "core/sequential_spec.h"
#include "core/server_spec.h"
#include "core/status.h"
#include "core/team_spec.h"
#include "core/train_defaults.h"

namespace kickoff {

// Upper bound on the matches of one batch (a week of a large cluster).
inline constexpr int64_t kMaxBatchMatches = 1'000'000;

// A model a team plays with: the one this batch trains on `team`'s passes
// at `level` (the team's registry entry passes it through `model_argv`).
struct ModelUse {
  std::string team;
  FeatureLevel level = FeatureLevel::kHigh;
  Sampling sampling = Sampling::kPass;  // of the samples it was trained on
};

struct MatchupSpec {
  std::string left;
  std::string right;
  int64_t rounds = 0;
  bool swap_sides = false;
  // Queued only once the batch's training has ended; implied by models.
  bool after_training = false;
  std::map<std::string, ModelUse> models;  // by the registry name of the team (left or right)

  int64_t MatchCount() const { return swap_sides ? 2 * rounds : rounds; }
};

struct LimitsSpec {
  int64_t attempts = 3;        // runs of one task before it is failed
  int64_t match_seconds = 0;   // wall-clock deadline; 0 = derived by the worker
  int64_t stall_seconds = 60;  // no log progress for this long = stalled
};

struct ExtractSpec {
  std::vector<std::string> teams;
  std::vector<FeatureLevel> levels;
  // The samplings (distinct), each its own shards; training trains each.
  // "sampling" is one name or an array of names.
  std::vector<Sampling> sampling = {Sampling::kPass};
};

// Epochs of one training at most (they are counted in an int).
inline constexpr int64_t kMaxEpochs = 1'000'000;

struct TrainSpec {
  std::vector<std::string> teams;
  std::vector<FeatureLevel> levels;
  std::vector<int64_t> hidden{train_defaults::kHidden.begin(), train_defaults::kHidden.end()};
  int64_t epochs = train_defaults::kEpochs;
  int64_t seed = train_defaults::kSeed;
  int64_t max_samples = train_defaults::kMaxSamples;
};

enum class ReportKind { kNone, kTable3, kTable2 };

struct ReportSpec {
  ReportKind kind = ReportKind::kNone;
  std::string baseline;
  std::string candidate;
};

struct BatchSpec {
  std::string name;
  std::string description;
  std::string server_profile;  // "" when the batch does not name one
  ServerOptions server_options;
  uint64_t seed = 1;
  int64_t priority = 0;
  std::vector<MatchupSpec> matchups;
  LimitsSpec limits;
  std::optional<ExtractSpec> extract;
  std::optional<TrainSpec> train;
  ReportSpec report;
  std::optional<SequentialSpec> sequential;
  bool null_test = false;

  int64_t MatchCount() const;
  // The matches queued at submission: those of the matchups that do not
  // wait for training (they come first in the order of match indexes).
  int64_t MatchesBeforeTraining() const;
  // The spec in its file format (a parse of it gives the same spec).
  nlohmann::json ToJson() const;
};

// Parses a batch file's document. Errors are "<source>: <pointer>: <message>"
// lines, every problem of the file at once.
Result<BatchSpec> ParseBatchSpec(const nlohmann::json& doc, const std::string& source);
Result<BatchSpec> LoadBatchSpec(const std::string& path);

// Checks team names against the registry: every matchup team exists, and the
// two teams of a matchup have different rcssserver names (and, in a null
// test, run the same program). Errors name the
// batch source and the JSON pointer. (A batch names its server profile only
// as a default: the same batch runs on minisim and on rcssserver.)
Status ValidateBatch(const BatchSpec& spec, const std::string& source, const TeamRegistry& teams);

}  // namespace kickoff

#endif  // KICKOFF_CORE_BATCH_SPEC_H_
