#include "core/task_payloads.h"

#include <algorithm>

#include "core/names.h"
#include "core/strict_json.h"

namespace kickoff::msg {
namespace {

using nlohmann::json;

json OptionsJson(const ServerOptions& options) {
  json j = json::object();
  for (const auto& [k, v] : options) {
    j[k] = v;
  }
  return j;
}

json LevelNames(const std::vector<FeatureLevel>& levels) {
  json j = json::array();
  for (FeatureLevel l : levels) {
    j.push_back(std::string(Name(l)));
  }
  return j;
}

// A level by name at pointer; false (and an error) when it is not one.
bool ReadLevel(const std::string& name, const std::string& pointer, Diagnostics& diag,
               FeatureLevel* out) {
  if (auto level = ParseFeatureLevel(name)) {
    *out = *level;
    return true;
  }
  diag.Add(pointer, "unknown level \"" + name + "\" (known: low, mid, high)");
  return false;
}

// A sampling by name at pointer; false (and an error) when it is not one.
bool ReadSamplingName(const std::string& name, const std::string& pointer, Diagnostics& diag,
                      Sampling* out) {
  if (auto m = ParseSampling(name)) {
    *out = *m;
    return true;
  }
  diag.Add(pointer, "unknown sampling \"" + name + "\" (known: pass, possession)");
  return false;
}

void RequireSafeName(const std::string& name, const std::string& pointer, Diagnostics& diag) {
  if (!IsSafeFileName(name)) {
    diag.Add(pointer, "\"" + name + "\" is not a safe file name");
  }
}

}  // namespace

json MatchPayload::ToJson() const {
  json j = {{"match", match.ToJson()},
            {"left", left.ToJson()},
            {"right", right.ToJson()},
            {"server", server.ToJson()},
            {"batch_options", OptionsJson(batch_options)},
            {"limits",
             {{"attempts", limits.attempts},
              {"match_seconds", limits.match_seconds},
              {"stall_seconds", limits.stall_seconds}}}};
  if (!models.empty()) {
    json m = json::object();
    for (const auto& [team, ref] : models) {
      m[team] = {{"task", ref.task},
                 {"artifact", ref.artifact},
                 {"team", ref.team},
                 {"level", std::string(Name(ref.level))},
                 {"sampling", std::string(Name(ref.sampling))}};
    }
    j["models"] = std::move(m);
  }
  return j;
}

Result<MatchPayload> MatchPayload::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  MatchPayload p;
  if (const json* m = r.Member("match", true)) {
    p.match = ReadMatchSpec(*m, "/match", diag);
  }
  if (const json* t = r.Member("left", true)) {
    p.left = ReadTeamSpec(*t, "/left", "/", diag);
  }
  if (const json* t = r.Member("right", true)) {
    p.right = ReadTeamSpec(*t, "/right", "/", diag);
  }
  if (const json* s = r.Member("server", true)) {
    p.server = ReadServerSpec(*s, "/server", diag);
  }
  if (const json* o = r.Member("batch_options", false)) {
    ReadServerOptions(*o, "/batch_options", diag, &p.batch_options);
  }
  if (const json* l = r.Object("limits", false)) {
    ObjectReader lr(*l, "/limits", diag);
    lr.PositiveInt("attempts", &p.limits.attempts, false);
    lr.Int("match_seconds", &p.limits.match_seconds, false);
    lr.Int("stall_seconds", &p.limits.stall_seconds, false);
    lr.Finish();
  }
  if (const json* all = r.Object("models", false)) {
    for (auto it = all->begin(); it != all->end(); ++it) {
      const std::string at = JsonPointerAppend("/models", it.key());
      ObjectReader mr(it.value(), at, diag);
      ModelRef ref;
      std::string level;
      mr.PositiveInt("task", &ref.task, true);
      if (mr.String("artifact", &ref.artifact, true)) {
        RequireSafeName(ref.artifact, mr.PointerOf("artifact"), diag);
      }
      mr.String("team", &ref.team, false);
      if (mr.String("level", &level, false)) {
        ReadLevel(level, mr.PointerOf("level"), diag, &ref.level);
      }
      if (std::string sampling; mr.String("sampling", &sampling, false)) {
        ReadSamplingName(sampling, mr.PointerOf("sampling"), diag, &ref.sampling);
      }
      mr.Finish();
      if (it.key() != p.match.left && it.key() != p.match.right) {
        diag.Add(at, "team " + it.key() + " does not play in this match");
      }
      p.models[it.key()] = std::move(ref);
    }
  }
  r.Finish();
  if (p.left.name != p.match.left || p.right.name != p.match.right) {
    diag.Add("", "the teams' entries (" + p.left.name + ", " + p.right.name +
                     ") are not the match's (" + p.match.left + ", " + p.match.right + ")");
  }
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return p;
}

json ExtractPayload::ToJson() const {
  json names = json::object();
  for (const auto& [team, name] : log_names) {
    names[team] = name;
  }
  json modes = json::array();
  for (Sampling m : sampling) {
    modes.push_back(std::string(Name(m)));
  }
  return {{"match_task", match_task}, {"artifact", artifact},
          {"log_id", log_id},         {"left", left},
          {"right", right},           {"teams", teams},
          {"log_teams", names},       {"levels", LevelNames(levels)},
          {"sampling", modes}};
}

Result<ExtractPayload> ExtractPayload::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  ExtractPayload p;
  r.PositiveInt("match_task", &p.match_task, true);
  if (r.String("artifact", &p.artifact, true)) {
    RequireSafeName(p.artifact, "/artifact", diag);
  }
  if (r.String("log_id", &p.log_id, true)) {
    RequireSafeName(p.log_id, "/log_id", diag);
  }
  r.String("left", &p.left, false);
  r.String("right", &p.right, false);
  r.StringArray("teams", &p.teams, true);
  std::vector<std::string> levels;
  if (r.StringArray("levels", &levels, true)) {
    for (size_t i = 0; i < levels.size(); ++i) {
      FeatureLevel level;
      if (ReadLevel(levels[i], JsonPointerAppend("/levels", i), diag, &level)) {
        p.levels.push_back(level);
      }
    }
  }
  std::vector<std::string> modes;
  if (r.StringArray("sampling", &modes, false)) {  // absent in payloads before sampling existed
    p.sampling.clear();
    for (size_t i = 0; i < modes.size(); ++i) {
      Sampling m;
      const std::string at = JsonPointerAppend("/sampling", i);
      if (!ReadSamplingName(modes[i], at, diag, &m)) {
        continue;
      }
      if (std::find(p.sampling.begin(), p.sampling.end(), m) != p.sampling.end()) {
        diag.Add(at, "sampling \"" + modes[i] + "\" is listed twice");
      } else {
        p.sampling.push_back(m);
      }
    }
    if (p.sampling.empty()) {
      diag.Add("/sampling", "must list at least one sampling");
    }
  }
  if (const json* names = r.Object("log_teams", true)) {
    ObjectReader nr(*names, "/log_teams", diag);
    for (const std::string& team : p.teams) {
      if (!nr.String(team, &p.log_names[team], true)) {
        p.log_names.erase(team);
      }
    }
    nr.Finish();
  }
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return p;
}

json TrainPayload::ToJson() const {
  return {{"batch", batch},
          {"team", team},
          {"level", std::string(Name(level))},
          {"sampling", std::string(Name(sampling))},
          {"hidden", hidden},
          {"epochs", epochs},
          {"seed", seed},
          {"max_samples", max_samples}};
}

Result<TrainPayload> TrainPayload::FromJson(const json& j, std::string_view source) {
  Diagnostics diag{std::string(source)};
  ObjectReader r(j, "", diag);
  TrainPayload p;
  r.PositiveInt("batch", &p.batch, true);
  if (r.String("team", &p.team, true)) {
    RequireSafeName(p.team, "/team", diag);
  }
  std::string level;
  if (r.String("level", &level, true)) {
    ReadLevel(level, "/level", diag, &p.level);
  }
  std::string sampling;
  if (r.String("sampling", &sampling, false)) {  // absent before sampling existed: pass
    ReadSamplingName(sampling, "/sampling", diag, &p.sampling);
  }
  if (r.PositiveInt("epochs", &p.epochs, false) && p.epochs > kMaxEpochs) {
    diag.Add("/epochs", "must be at most " + std::to_string(kMaxEpochs));
  }
  r.Int("seed", &p.seed, false);
  r.PositiveInt("max_samples", &p.max_samples, false);
  if (const json* h = r.Member("hidden", false)) {
    if (!h->is_array()) {
      diag.Add("/hidden", "must be an array of layer widths");
    } else {
      p.hidden.clear();
      for (size_t i = 0; i < h->size(); ++i) {
        const std::optional<int64_t> w = AsInt((*h)[i]);
        if (!w || *w < 1 || *w > 4096) {
          diag.Add(JsonPointerAppend("/hidden", i), "must be a layer width from 1 to 4096");
        } else {
          p.hidden.push_back(*w);
        }
      }
    }
  }
  r.Finish();
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  return p;
}

}  // namespace kickoff::msg
