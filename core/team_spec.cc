#include "core/team_spec.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "core/names.h"
#include "core/strict_json.h"

namespace kickoff {
namespace {

using nlohmann::json;

std::string PlaceholderValue(const std::string& name, const ArgvValues& v) {
  if (name == "host") return v.host;
  if (name == "port") return std::to_string(v.port);
  if (name == "coach_port") return std::to_string(v.coach_port);
  if (name == "olcoach_port") return std::to_string(v.olcoach_port);
  if (name == "team_name") return v.team_name;
  if (name == "seed") return std::to_string(v.seed);
  if (name == "run_dir") return v.run_dir;
  if (name == "side") return v.side;
  if (name == "model") return v.model;
  return {};
}

}  // namespace

const std::vector<std::string>& ArgvPlaceholders() {
  static const std::vector<std::string> names = {"host",      "port", "coach_port", "olcoach_port",
                                                 "team_name", "seed", "run_dir",    "side"};
  return names;
}

std::optional<std::string> FindBadPlaceholder(const std::string& arg, bool allow_model) {
  const auto& known = ArgvPlaceholders();
  size_t pos = 0;
  while ((pos = arg.find_first_of("{}", pos)) != std::string::npos) {
    if (arg[pos] == '}') {
      return std::string("}");
    }
    size_t end = arg.find('}', pos);
    if (end == std::string::npos) {
      return std::string("{");
    }
    std::string name = arg.substr(pos + 1, end - pos - 1);
    if (std::find(known.begin(), known.end(), name) == known.end() && !(allow_model && name == "model")) {
      return "{" + name + "}";
    }
    pos = end + 1;
  }
  return std::nullopt;
}

std::vector<std::string> ExpandArgv(const std::vector<std::string>& argv, const ArgvValues& v) {
  std::vector<std::string> out;
  out.reserve(argv.size());
  for (const auto& arg : argv) {
    std::string s;
    size_t pos = 0;
    while (true) {
      size_t open = arg.find('{', pos);
      if (open == std::string::npos) {
        s.append(arg, pos);
        break;
      }
      size_t close = arg.find('}', open);
      s.append(arg, pos, open - pos);
      s += PlaceholderValue(arg.substr(open + 1, close - open - 1), v);
      pos = close + 1;
    }
    out.push_back(std::move(s));
  }
  return out;
}

json TeamSpec::ToJson() const {
  json j = {{"name", name},           {"team_name", team_name}, {"argv", argv},
            {"synch_mode", synch_mode}, {"detaches", detaches}, {"server_options", json::object()}};
  if (!working_dir.empty()) {
    j["working_dir"] = working_dir;
  }
  if (!model_argv.empty()) {
    j["model_argv"] = model_argv;
  }
  for (const auto& [k, v] : server_options) {
    j["server_options"][k] = v;
  }
  return j;
}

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
    std::string p = JsonPointerAppend("/teams", i);
    ObjectReader r((*teams)[i], p, diag);
    TeamSpec t;
    if (r.String("name", &t.name, true)) {
      if (!IsValidConfigName(t.name)) {
        diag.Add(r.PointerOf("name"), "must be 1-64 characters of [A-Za-z0-9_.-]");
      } else if (!names.insert(t.name).second) {
        diag.Add(r.PointerOf("name"), "duplicate team name \"" + t.name + "\"");
      }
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
        if (auto bad = FindBadPlaceholder(t.argv[a])) {
          std::string known;
          for (const auto& k : ArgvPlaceholders()) {
            known += (known.empty() ? "{" : ", {") + k + "}";
          }
          diag.Add(JsonPointerAppend(r.PointerOf("argv"), a),
                   "unknown placeholder " + *bad + " (known: " + known + ")");
        }
      }
    }
    if (r.StringArray("model_argv", &t.model_argv, false)) {
      bool has_model = false;
      for (size_t a = 0; a < t.model_argv.size(); ++a) {
        has_model = has_model || t.model_argv[a].find("{model}") != std::string::npos;
        if (auto bad = FindBadPlaceholder(t.model_argv[a], true)) {
          diag.Add(JsonPointerAppend(r.PointerOf("model_argv"), a), "unknown placeholder " + *bad);
        }
      }
      if (!has_model) {
        diag.Add(r.PointerOf("model_argv"), "must pass the model file: no {model} in it");
      }
    }
    if (r.String("working_dir", &t.working_dir, false)) {
      if (t.working_dir.empty()) {
        diag.Add(r.PointerOf("working_dir"), "must not be empty (leave it out for the run directory)");
      } else if (std::filesystem::path(t.working_dir).is_relative()) {
        t.working_dir = (std::filesystem::path(base_dir) / t.working_dir).lexically_normal().string();
      }
    }
    r.Bool("synch_mode", &t.synch_mode, false);
    r.Bool("detaches", &t.detaches, false);
    if (const json* opts = r.Member("server_options", false)) {
      ReadServerOptions(*opts, r.PointerOf("server_options"), diag, &t.server_options);
    }
    r.Finish();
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
