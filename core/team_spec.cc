#include "core/team_spec.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "core/names.h"
#include "core/sha256.h"
#include "core/strict_json.h"

namespace kickoff {
namespace {

using nlohmann::json;

}  // namespace

json TeamSpec::ToJson() const {
  json j = {{"name", name},         {"team_name", team_name},
            {"argv", argv},         {"synch_mode", synch_mode},
            {"detaches", detaches}, {"server_options", json::object()}};
  if (!working_dir.empty()) {
    j["working_dir"] = working_dir;
  }
  if (!model_argv.empty()) {
    j["model_argv"] = model_argv;
  }
  for (const auto& [k, v] : server_options) {
    j["server_options"][k] = v;
  }
  if (!env.empty()) {
    j["env"] = env;
  }
  return j;
}

json ProgramOf(const TeamSpec& team) {
  json j = team.ToJson();
  j.erase("name");
  j.erase("team_name");
  return j;
}

std::string ProgramDifference(const TeamSpec& a, const TeamSpec& b) {
  const json pa = ProgramOf(a), pb = ProgramOf(b);
  std::set<std::string> keys;
  for (const json* p : {&pa, &pb}) {
    for (const auto& [k, v] : p->items()) {
      keys.insert(k);
    }
  }
  std::string out;
  for (const std::string& k : keys) {
    const auto ia = pa.find(k), ib = pb.find(k);
    if (ia == pa.end() || ib == pb.end() || *ia != *ib) {
      out += (out.empty() ? "" : ", ") + k;
    }
  }
  return out;
}

std::string ProgramDigest(const TeamSpec& team) { return Sha256Hex(ProgramOf(team).dump()); }

const TeamSpec* TeamRegistry::Find(const std::string& name) const {
  for (const auto& t : teams_) {
    if (t.name == name) {
      return &t;
    }
  }
  return nullptr;
}

json TeamRegistry::ToJson() const {
  json teams = json::array();
  for (const auto& t : teams_) {
    teams.push_back(t.ToJson());
  }
  return {{"teams", teams}};
}

TeamSpec ReadTeamSpec(const json& entry, const std::string& pointer, const std::string& base_dir,
                      Diagnostics& diag) {
  ObjectReader r(entry, pointer, diag);
  TeamSpec t;
  if (r.String("name", &t.name, true) && !IsValidConfigName(t.name)) {
    diag.Add(r.PointerOf("name"), "must be 1-64 characters of [A-Za-z0-9_.-]");
  }
  if (r.String("team_name", &t.team_name, true) && !IsValidRcssTeamName(t.team_name)) {
    diag.Add(r.PointerOf("team_name"),
             "\"" + t.team_name + "\" is not a valid rcssserver team name (1-15 of [A-Za-z0-9_-])");
  }
  if (r.StringArray("argv", &t.argv, true)) {
    if (t.argv.empty() || t.argv[0].empty()) {
      diag.Add(r.PointerOf("argv"), "must start with the program to run");
    }
    for (size_t a = 0; a < t.argv.size(); ++a) {
      if (auto bad = FindBadPlaceholder(t.argv[a], PlaceholderSet::kTeam)) {
        diag.Add(JsonPointerAppend(r.PointerOf("argv"), a),
                 "unknown placeholder " + *bad +
                     " (known: " + KnownPlaceholders(PlaceholderSet::kTeam) + ")");
      }
    }
  }
  if (r.StringArray("model_argv", &t.model_argv, false)) {
    bool has_model = false;
    for (size_t a = 0; a < t.model_argv.size(); ++a) {
      has_model = has_model || t.model_argv[a].find("{model}") != std::string::npos;
      if (auto bad = FindBadPlaceholder(t.model_argv[a], PlaceholderSet::kModel)) {
        diag.Add(JsonPointerAppend(r.PointerOf("model_argv"), a), "unknown placeholder " + *bad);
      }
    }
    if (!has_model) {
      diag.Add(r.PointerOf("model_argv"), "must pass the model file: no {model} in it");
    }
  }
  if (r.String("working_dir", &t.working_dir, false)) {
    if (t.working_dir.empty()) {
      diag.Add(r.PointerOf("working_dir"),
               "must not be empty (leave it out for the run directory)");
    } else if (auto bad = FindBadPlaceholder(t.working_dir, PlaceholderSet::kTeam)) {
      diag.Add(r.PointerOf("working_dir"), "unknown placeholder " + *bad + " (known: " +
                                               KnownPlaceholders(PlaceholderSet::kTeam) + ")");
    } else if (t.working_dir[0] != '{' && std::filesystem::path(t.working_dir).is_relative()) {
      t.working_dir = (std::filesystem::path(base_dir) / t.working_dir).lexically_normal().string();
    }
  }
  r.Bool("synch_mode", &t.synch_mode, false);
  r.Bool("detaches", &t.detaches, false);
  if (const json* opts = r.Member("server_options", false)) {
    ReadServerOptions(*opts, r.PointerOf("server_options"), diag, &t.server_options);
  }
  if (const json* env = r.Member("env", false)) {
    ReadEnvironment(*env, r.PointerOf("env"), PlaceholderSet::kTeam, diag, &t.env);
  }
  r.Finish();
  return t;
}

Result<TeamRegistry> TeamRegistry::Parse(const json& doc, const std::string& source,
                                         const std::string& base_dir) {
  Diagnostics diag(source);
  TeamRegistry reg;
  reg.source_ = source;
  ObjectReader top(doc, "", diag);
  std::string description;
  top.String("description", &description, false);
  const json* teams = top.Member("teams", true);
  top.Finish();
  if (teams != nullptr && !teams->is_array()) {
    diag.Add("/teams", "must be an array of team entries");
    teams = nullptr;
  }
  if (teams != nullptr && teams->empty()) {
    diag.Add("/teams", "must list at least one team");
  }
  std::set<std::string> names;
  for (size_t i = 0; teams != nullptr && i < teams->size(); ++i) {
    const std::string p = JsonPointerAppend("/teams", i);
    TeamSpec t = ReadTeamSpec((*teams)[i], p, base_dir, diag);
    if (!t.name.empty() && !names.insert(t.name).second) {
      diag.Add(JsonPointerAppend(p, "name"), "duplicate team name \"" + t.name + "\"");
    }
    reg.teams_.push_back(std::move(t));
  }
  if (!diag.empty()) {
    return diag.ToStatus();
  }
  return reg;
}

Result<TeamRegistry> TeamRegistry::Load(const std::string& path) {
  KICKOFF_ASSIGN_OR_RETURN(json doc, ReadStrictJsonFile(path));
  std::filesystem::path base = std::filesystem::absolute(path).parent_path();
  return Parse(doc, path, base.string());
}

}  // namespace kickoff
