#include "core/batch_spec.h"

#include <algorithm>
#include <set>

#include "core/names.h"
#include "core/strict_json.h"

namespace kickoff {
namespace {

using nlohmann::json;

constexpr std::string_view kNameRule = "must be 1-64 characters of [A-Za-z0-9_.-]";

std::string_view ReportKindName(ReportKind k) {
  switch (k) {
    case ReportKind::kNone:
      return "none";
    case ReportKind::kTable3:
      return "table3";
    case ReportKind::kTable2:
      return "table2";
  }
  return "none";
}

// Reads a "teams" list: non-empty, valid names, no duplicates.
void ReadTeamList(ObjectReader& r, Diagnostics& diag, std::vector<std::string>* out) {
  if (!r.StringArray("teams", out, true)) {
    return;
  }
  if (out->empty()) {
    diag.Add(r.PointerOf("teams"), "must list at least one team");
  }
  std::set<std::string> seen;
  for (size_t i = 0; i < out->size(); ++i) {
    const std::string& t = (*out)[i];
    std::string p = JsonPointerAppend(r.PointerOf("teams"), i);
    if (!IsValidConfigName(t)) {
      diag.Add(p, std::string(kNameRule));
    } else if (!seen.insert(t).second) {
      diag.Add(p, "team \"" + t + "\" is listed twice");
    }
  }
}

void ReadLevels(ObjectReader& r, Diagnostics& diag, std::vector<FeatureLevel>* out) {
  std::vector<std::string> names;
  if (!r.StringArray("levels", &names, true)) {
    return;
  }
  if (names.empty()) {
    diag.Add(r.PointerOf("levels"), "must list at least one of \"low\", \"mid\", \"high\"");
  }
  for (size_t i = 0; i < names.size(); ++i) {
    std::string p = JsonPointerAppend(r.PointerOf("levels"), i);
    auto level = ParseFeatureLevel(names[i]);
    if (!level) {
      diag.Add(p, "unknown level \"" + names[i] + "\" (low, mid or high)");
    } else if (std::find(out->begin(), out->end(), *level) != out->end()) {
      diag.Add(p, "level \"" + names[i] + "\" is listed twice");
    } else {
      out->push_back(*level);
    }
  }
}

// "sampling": "pass" | "possession" | an array of them (distinct).
void ReadSampling(ObjectReader& r, Diagnostics& diag, std::vector<Sampling>* out) {
  const json* v = r.Member("sampling", false);
  if (v == nullptr) {
    return;
  }
  std::vector<std::string> names;
  const bool one = v->is_string();
  if (one) {
    names.emplace_back();
    r.String("sampling", &names[0], true);
  } else if (!r.StringArray("sampling", &names, true)) {
    return;
  }
  out->clear();
  const std::string p = r.PointerOf("sampling");
  if (names.empty()) {
    diag.Add(p, "must be \"pass\", \"possession\" or a non-empty array of them");
  }
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string at = one ? p : JsonPointerAppend(p, i);
    const std::optional<Sampling> m = ParseSampling(names[i]);
    if (!m) {
      diag.Add(at, "unknown sampling \"" + names[i] + "\" (pass or possession)");
    } else if (std::find(out->begin(), out->end(), *m) != out->end()) {
      diag.Add(at, "sampling \"" + names[i] + "\" is listed twice");
    } else {
      out->push_back(*m);
    }
  }
}

void ReadMatchups(const json& value, Diagnostics& diag, std::vector<MatchupSpec>* out) {
  if (!value.is_array()) {
    diag.Add("/matchups", "must be an array of matchups");
    return;
  }
  if (value.empty()) {
    diag.Add("/matchups", "must list at least one matchup");
  }
  std::set<std::pair<std::string, std::string>> seen;
  for (size_t i = 0; i < value.size(); ++i) {
    std::string p = JsonPointerAppend("/matchups", i);
    ObjectReader r(value[i], p, diag);
    MatchupSpec m;
    bool have_left = r.String("left", &m.left, true);
    bool have_right = r.String("right", &m.right, true);
    if (have_left && !IsValidConfigName(m.left)) {
      diag.Add(r.PointerOf("left"), std::string(kNameRule));
    }
    if (have_right && !IsValidConfigName(m.right)) {
      diag.Add(r.PointerOf("right"), std::string(kNameRule));
    }
    if (r.PositiveInt("rounds", &m.rounds, true) && m.rounds > kMaxBatchMatches) {
      diag.Add(r.PointerOf("rounds"), "must be at most " + std::to_string(kMaxBatchMatches));
      m.rounds = 0;
    }
    r.Bool("swap_sides", &m.swap_sides, false);
    r.Bool("after_training", &m.after_training, false);
    if (const json* models = r.Member("models", false)) {
      if (!models->is_object() || models->empty()) {
        diag.Add(p + "/models",
                 "must be an object: {\"TEAM\": {\"team\": DATASET_TEAM, \"level\": LEVEL}}");
      } else {
        for (const auto& [team, use] : models->items()) {
          const std::string mp = p + "/models/" + team;
          if (team != m.left && team != m.right) {
            diag.Add(mp, "team \"" + team + "\" does not play in this matchup");
          }
          ObjectReader mr(use, mp, diag);
          ModelUse u;
          std::string level = "high", sampling = "pass";
          mr.String("team", &u.team, true);
          mr.String("level", &level, false);
          mr.String("sampling", &sampling, false);
          mr.Finish();
          if (auto l = ParseFeatureLevel(level)) {
            u.level = *l;
          } else {
            diag.Add(mp + "/level", "must be one of low, mid, high");
          }
          if (auto sm = ParseSampling(sampling)) {
            u.sampling = *sm;
          } else {
            diag.Add(mp + "/sampling", "must be pass or possession");
          }
          m.models[team] = u;
        }
        m.after_training = true;
      }
    }
    r.Finish();
    if (have_left && have_right) {
      auto key = std::minmax(m.left, m.right);
      if (!seen.insert({key.first + (m.after_training ? "\n2" : "\n1"), key.second}).second) {
        diag.Add(p, "pairing " + m.left + " vs " + m.right + " appears twice" +
                        (m.after_training ? " after training" : "") +
                        " (merge the two into one matchup)");
      }
    }
    out->push_back(std::move(m));
  }
}

std::set<std::string> MatchupTeams(const BatchSpec& spec) {
  std::set<std::string> teams;
  for (const auto& m : spec.matchups) {
    teams.insert(m.left);
    teams.insert(m.right);
  }
  return teams;
}

void CheckTeamsPlay(const std::vector<std::string>& teams, const std::set<std::string>& playing,
                    const std::string& pointer, Diagnostics& diag) {
  for (size_t i = 0; i < teams.size(); ++i) {
    if (playing.count(teams[i]) == 0) {
      diag.Add(JsonPointerAppend(pointer, i),
               "team \"" + teams[i] + "\" plays in none of the matchups");
    }
  }
}

json LevelNames(const std::vector<FeatureLevel>& levels) {
  json a = json::array();
  for (auto l : levels) {
    a.push_back(std::string(Name(l)));
  }
  return a;
}

}  // namespace

int64_t BatchSpec::MatchCount() const {
  int64_t n = 0;
  for (const auto& m : matchups) {
    n += m.MatchCount();
  }
  return n;
}

int64_t BatchSpec::MatchesBeforeTraining() const {
  int64_t n = 0;
  for (const auto& m : matchups) {
    n += m.after_training ? 0 : m.MatchCount();  // models imply after_training
  }
  return n;
}

json BatchSpec::ToJson() const {
  json j;
  j["name"] = name;
  if (!description.empty()) {
    j["description"] = description;
  }
  if (!server_profile.empty() || !server_options.empty()) {
    json s = json::object();
    if (!server_profile.empty()) {
      s["profile"] = server_profile;
    }
    if (!server_options.empty()) {
      s["options"] = json::object();
      for (const auto& [k, v] : server_options) {
        s["options"][k] = v;
      }
    }
    j["server"] = s;
  }
  j["seed"] = seed;
  j["priority"] = priority;
  j["matchups"] = json::array();
  for (const auto& m : matchups) {
    json mj = {
        {"left", m.left}, {"right", m.right}, {"rounds", m.rounds}, {"swap_sides", m.swap_sides}};
    if (m.after_training) {
      mj["after_training"] = true;
    }
    for (const auto& [team, use] : m.models) {
      mj["models"][team] = {{"team", use.team}, {"level", std::string(Name(use.level))}};
      if (use.sampling != Sampling::kPass) {
        mj["models"][team]["sampling"] = std::string(Name(use.sampling));
      }
    }
    j["matchups"].push_back(mj);
  }
  j["limits"] = {{"attempts", limits.attempts},
                 {"match_seconds", limits.match_seconds},
                 {"stall_seconds", limits.stall_seconds}};
  if (extract) {
    j["extract"] = {{"teams", extract->teams}, {"levels", LevelNames(extract->levels)}};
    if (extract->sampling != std::vector<Sampling>{Sampling::kPass}) {
      json& names = j["extract"]["sampling"] = json::array();
      for (Sampling m : extract->sampling) {
        names.push_back(std::string(Name(m)));
      }
    }
  }
  if (train) {
    j["train"] = {{"teams", train->teams},   {"levels", LevelNames(train->levels)},
                  {"hidden", train->hidden}, {"epochs", train->epochs},
                  {"seed", train->seed},     {"max_samples", train->max_samples}};
  }
  if (report.kind != ReportKind::kNone) {
    json r = {{"kind", std::string(ReportKindName(report.kind))}};
    if (!report.baseline.empty()) {
      r["baseline"] = report.baseline;
    }
    if (!report.candidate.empty()) {
      r["candidate"] = report.candidate;
    }
    j["report"] = r;
  }
  if (sequential) {
    j["sequential"] = sequential->ToJson();
  }
  if (null_test) {
    j["null_test"] = true;
  }
  return j;
}

namespace {

void ReadServerSection(const json& server, Diagnostics& diag, BatchSpec& spec) {
  ObjectReader r(server, "/server", diag);
  if (r.String("profile", &spec.server_profile, false) && !IsValidConfigName(spec.server_profile)) {
    diag.Add("/server/profile", std::string(kNameRule));
  }
  if (const json* opts = r.Member("options", false)) {
    ReadServerOptions(*opts, "/server/options", diag, &spec.server_options);
  }
  r.Finish();
}

void ReadLimits(const json& limits, Diagnostics& diag, LimitsSpec& out) {
  ObjectReader r(limits, "/limits", diag);
  r.PositiveInt("attempts", &out.attempts, false);
  if (r.Int("match_seconds", &out.match_seconds, false) && out.match_seconds < 0) {
    diag.Add("/limits/match_seconds", "must be 0 (derived) or a positive number of seconds");
  }
  r.PositiveInt("stall_seconds", &out.stall_seconds, false);
  r.Finish();
}

ExtractSpec ReadExtract(const json& extract, Diagnostics& diag) {
  ObjectReader r(extract, "/extract", diag);
  ExtractSpec e;
  ReadTeamList(r, diag, &e.teams);
  ReadLevels(r, diag, &e.levels);
  ReadSampling(r, diag, &e.sampling);
  r.Finish();
  return e;
}

void ReadHidden(const json& hidden, Diagnostics& diag, std::vector<int64_t>* out) {
  out->clear();
  if (!hidden.is_array() || hidden.empty()) {
    diag.Add("/train/hidden", "must be a non-empty array of layer widths");
    return;
  }
  for (size_t i = 0; i < hidden.size(); ++i) {
    const std::optional<int64_t> w = AsInt(hidden[i]);
    if (!w || *w < 1 || *w > 4096) {
      diag.Add(JsonPointerAppend("/train/hidden", i), "must be an integer from 1 to 4096");
    } else {
      out->push_back(*w);
    }
  }
}

TrainSpec ReadTrain(const json& train, Diagnostics& diag) {
  ObjectReader r(train, "/train", diag);
  TrainSpec t;
  ReadTeamList(r, diag, &t.teams);
  ReadLevels(r, diag, &t.levels);
  if (const json* hidden = r.Member("hidden", false)) {
    ReadHidden(*hidden, diag, &t.hidden);
  }
  if (r.PositiveInt("epochs", &t.epochs, false) && t.epochs > kMaxEpochs) {
    diag.Add("/train/epochs", "must be at most " + std::to_string(kMaxEpochs));
  }
  r.Int("seed", &t.seed, false);
  r.PositiveInt("max_samples", &t.max_samples, false);
  r.Finish();
  return t;
}

ReportSpec ReadReport(const json& report, Diagnostics& diag) {
  ObjectReader r(report, "/report", diag);
  ReportSpec out;
  std::string kind;
  if (r.String("kind", &kind, true)) {
    if (kind == "table3") {
      out.kind = ReportKind::kTable3;
    } else if (kind == "table2") {
      out.kind = ReportKind::kTable2;
    } else if (kind == "none") {
      out.kind = ReportKind::kNone;
    } else {
      diag.Add("/report/kind", "unknown report kind \"" + kind + "\" (table3, table2 or none)");
    }
  }
  const bool needs_pair = out.kind == ReportKind::kTable3;
  r.String("baseline", &out.baseline, needs_pair);
  r.String("candidate", &out.candidate, needs_pair);
  r.Finish();
  return out;
}

// Training needs the extraction of its teams at its levels.
void CheckTrainAgainstExtract(const BatchSpec& spec, Diagnostics& diag) {
  if (!spec.extract) {
    diag.Add("/train", "needs an \"extract\" section that produces its datasets");
    return;
  }
  const auto& et = spec.extract->teams;
  const auto& el = spec.extract->levels;
  for (size_t i = 0; i < spec.train->teams.size(); ++i) {
    if (std::find(et.begin(), et.end(), spec.train->teams[i]) == et.end()) {
      diag.Add(JsonPointerAppend("/train/teams", i),
               "team \"" + spec.train->teams[i] + "\" is not in /extract/teams");
    }
  }
  for (size_t i = 0; i < spec.train->levels.size(); ++i) {
    if (std::find(el.begin(), el.end(), spec.train->levels[i]) == el.end()) {
      diag.Add(
          JsonPointerAppend("/train/levels", i),
          "level \"" + std::string(Name(spec.train->levels[i])) + "\" is not in /extract/levels");
    }
  }
}

// A matchup after training needs the training, and a model it plays with
// needs its team and level trained.
void CheckMatchupsAfterTraining(const BatchSpec& spec, Diagnostics& diag) {
  for (size_t i = 0; i < spec.matchups.size(); ++i) {
    const MatchupSpec& m = spec.matchups[i];
    const std::string p = JsonPointerAppend("/matchups", i);
    if (m.after_training && !spec.train) {
      diag.Add(p,
               "plays after training (models or after_training), but the batch has no \"train\" "
               "section");
      continue;
    }
    for (const auto& [team, use] : m.models) {
      const auto& tt = spec.train->teams;
      const auto& tl = spec.train->levels;
      if (std::find(tt.begin(), tt.end(), use.team) == tt.end()) {
        diag.Add(p + "/models/" + team + "/team",
                 "no model of \"" + use.team + "\": it is not in /train/teams");
      } else if (std::find(tl.begin(), tl.end(), use.level) == tl.end()) {
        diag.Add(p + "/models/" + team + "/level",
                 "level \"" + std::string(Name(use.level)) + "\" is not in /train/levels");
      } else if (spec.extract &&
                 std::find(spec.extract->sampling.begin(), spec.extract->sampling.end(),
                           use.sampling) == spec.extract->sampling.end()) {
        diag.Add(
            p + "/models/" + team + "/sampling",
            "sampling \"" + std::string(Name(use.sampling)) + "\" is not in /extract/sampling");
      }
    }
  }
}

void CheckReport(const BatchSpec& spec, const std::set<std::string>& playing, Diagnostics& diag) {
  if (spec.report.kind == ReportKind::kTable3) {
    for (const char* key : {"baseline", "candidate"}) {
      const std::string& team = key[0] == 'b' ? spec.report.baseline : spec.report.candidate;
      if (!team.empty() && playing.count(team) == 0) {
        diag.Add(std::string("/report/") + key,
                 "team \"" + team + "\" plays in none of the matchups");
      }
    }
    if (!spec.report.baseline.empty() && spec.report.baseline == spec.report.candidate) {
      diag.Add("/report/candidate", "must differ from the baseline");
    }
  }
  if (spec.report.kind == ReportKind::kTable2 && !spec.train) {
    diag.Add("/report/kind", "table2 needs a \"train\" section");
  }
}

// A null test plays pairs, and no team of it plays with a model (which
// would make it another program than its twin).
void CheckNullTest(const BatchSpec& spec, Diagnostics& diag) {
  for (size_t i = 0; spec.null_test && i < spec.matchups.size(); ++i) {
    const MatchupSpec& m = spec.matchups[i];
    const std::string p = JsonPointerAppend("/matchups", i);
    if (!m.swap_sides) {
      diag.Add(p + "/swap_sides",
               "a null test plays pairs with the sides swapped: set \"swap_sides\": true");
    }
    if (!m.models.empty()) {
      diag.Add(p + "/models",
               "a null test's teams play without models (a team with a model is not the program "
               "its twin is)");
    }
  }
}

// The checks across sections, only on what parsed.
void CheckAcrossSections(const BatchSpec& spec, Diagnostics& diag) {
  int64_t total = 0;
  for (const auto& m : spec.matchups) {
    total += m.MatchCount();
  }
  if (total > kMaxBatchMatches) {
    diag.Add("/matchups", "the batch has " + std::to_string(total) +
                              " matches or more; the limit is " + std::to_string(kMaxBatchMatches) +
                              " (split it into several batches)");
  }
  const std::set<std::string> playing = MatchupTeams(spec);
  if (spec.extract) {
    CheckTeamsPlay(spec.extract->teams, playing, "/extract/teams", diag);
  }
  if (spec.train) {
    CheckTrainAgainstExtract(spec, diag);
  }
  CheckMatchupsAfterTraining(spec, diag);
  CheckReport(spec, playing, diag);
  CheckNullTest(spec, diag);
  LayoutSequential(spec, diag);
}

}  // namespace

Result<BatchSpec> ParseBatchSpec(const json& doc, const std::string& source) {
  Diagnostics diag(source);
  BatchSpec spec;
  ObjectReader top(doc, "", diag);
  if (top.String("name", &spec.name, true) && !IsValidConfigName(spec.name)) {
    diag.Add("/name", std::string(kNameRule));
  }
  top.String("description", &spec.description, false);
  if (const json* server = top.Member("server", false)) {
    ReadServerSection(*server, diag, spec);
  }
  int64_t seed = 1;
  if (top.Int("seed", &seed, false)) {
    if (seed < 0) {
      diag.Add("/seed", "must be a non-negative integer");
    }
    spec.seed = static_cast<uint64_t>(seed);
  }
  top.Int("priority", &spec.priority, false);
  if (const json* matchups = top.Member("matchups", true)) {
    ReadMatchups(*matchups, diag, &spec.matchups);
  }
  if (const json* limits = top.Member("limits", false)) {
    ReadLimits(*limits, diag, spec.limits);
  }
  if (const json* extract = top.Member("extract", false)) {
    spec.extract = ReadExtract(*extract, diag);
  }
  if (const json* train = top.Member("train", false)) {
    spec.train = ReadTrain(*train, diag);
  }
  if (const json* report = top.Member("report", false)) {
    spec.report = ReadReport(*report, diag);
  }
  if (const json* sequential = top.Member("sequential", false)) {
    spec.sequential = ReadSequential(*sequential, diag);
  }
  top.Bool("null_test", &spec.null_test, false);
  top.Finish();
  CheckAcrossSections(spec, diag);
  if (!diag.empty()) {
    return diag.ToStatus();
  }
  return spec;
}

Result<BatchSpec> LoadBatchSpec(const std::string& path) {
  KICKOFF_ASSIGN_OR_RETURN(json doc, ReadStrictJsonFile(path));
  return ParseBatchSpec(doc, path);
}

Status ValidateBatch(const BatchSpec& spec, const std::string& source, const TeamRegistry& teams) {
  Diagnostics diag(source);
  auto unknown = [&](const std::string& team, const std::string& pointer) {
    diag.Add(pointer, "unknown team \"" + team + "\" (not in " + teams.source() + ")");
  };
  for (size_t i = 0; i < spec.matchups.size(); ++i) {
    const MatchupSpec& m = spec.matchups[i];
    std::string p = JsonPointerAppend("/matchups", i);
    const TeamSpec* left = teams.Find(m.left);
    const TeamSpec* right = teams.Find(m.right);
    if (left == nullptr) {
      unknown(m.left, p + "/left");
    }
    if (right == nullptr) {
      unknown(m.right, p + "/right");
    }
    for (const auto& [team, use] : m.models) {
      const TeamSpec* t = teams.Find(team);
      if (t != nullptr && t->model_argv.empty()) {
        diag.Add(p + "/models/" + team, "team \"" + team +
                                            "\" takes no model: its registry entry in " +
                                            teams.source() + " has no model_argv");
      }
    }
    if (left != nullptr && right != nullptr && left->team_name == right->team_name) {
      diag.Add(p, "both teams use the rcssserver name \"" + left->team_name +
                      "\": the server would put them on one side (give one a different team_name)");
    }
    if (spec.null_test && left != nullptr && right != nullptr) {
      if (const std::string d = ProgramDifference(*left, *right); !d.empty()) {
        diag.Add(p, "a null test puts a team against itself, but \"" + m.left + "\" and \"" +
                        m.right + "\" run different programs (their " + d + " differ in " +
                        teams.source() + ")");
      }
    }
  }
  return diag.ToStatus();
}

}  // namespace kickoff
