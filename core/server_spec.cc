#include "core/server_spec.h"

#include <algorithm>
#include <array>
#include <cctype>

#include "core/names.h"
#include "core/sha256.h"

namespace kickoff {
namespace {

using nlohmann::json;

struct Reserved {
  std::string_view name;
  std::string_view why;
};

constexpr std::array<Reserved, 10> kReserved = {{
    {"server::port", "is set by the worker for every match (its port block)"},
    {"server::coach_port", "is set by the worker for every match (its port block)"},
    {"server::olcoach_port", "is set by the worker for every match (its port block)"},
    {"server::game_log_dir", "is set by the worker to the match's run directory"},
    {"server::text_log_dir", "is set by the worker to the match's run directory"},
    {"server::team_l_start", "would make the server start a team itself; the worker starts teams"},
    {"server::team_r_start", "would make the server start a team itself; the worker starts teams"},
    {"CSVSaver::filename", "is set by the worker to the match's run directory"},
    {"player::random_seed", "is set by the worker from the match seed"},
    {"server::random_seed",
     "does not exist in rcssserver (a fatal unknown option); the worker sets player::random_seed"},
}};

bool IsOptionName(std::string_view name) {
  auto sep = name.find("::");
  if (sep == std::string_view::npos || sep == 0 || sep + 2 >= name.size()) {
    return false;
  }
  for (size_t i = 0; i < name.size(); ++i) {
    if (i == sep || i == sep + 1) {
      continue;
    }
    char c = name[i];
    bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    if (!ok || (i < sep && c == '_')) {
      return false;
    }
  }
  return true;
}

}  // namespace

void ReadServerOptions(const json& value, const std::string& pointer, Diagnostics& diag,
                       ServerOptions* out) {
  if (!value.is_object()) {
    diag.Add(pointer, "must be an object of \"namespace::name\": value");
    return;
  }
  for (const auto& [name, v] : value.items()) {
    std::string p = JsonPointerAppend(pointer, name);
    if (!IsOptionName(name)) {
      diag.Add(p, "option names look like \"server::name\"");
      continue;
    }
    const std::string& option =
        name;  // a structured binding cannot be captured before C++20 in clang 14
    auto reserved = std::find_if(kReserved.begin(), kReserved.end(),
                                 [&](const Reserved& r) { return r.name == option; });
    if (reserved != kReserved.end()) {
      diag.Add(p, std::string(reserved->why));
      continue;
    }
    if (!v.is_boolean() && !v.is_number() && !v.is_string()) {
      diag.Add(p, "must be a boolean, a number or a string");
      continue;
    }
    (*out)[name] = v;
  }
}

std::string FormatServerArg(const std::string& name, const json& value) {
  std::string out = name + "=";
  if (auto text = AsString(value)) {
    out += "'" + *text + "'";
  } else if (auto flag = AsBool(value)) {
    out += *flag ? "true" : "false";
  } else {
    out += value.dump();
  }
  return out;
}

bool OptionIsTrue(const json& value) {
  if (auto flag = AsBool(value)) {
    return *flag;
  }
  if (auto n = AsInt(value)) {
    return *n == 1;
  }
  if (auto text = AsString(value)) {
    std::string s = *text;
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s == "true" || s == "on" || s == "1";
  }
  return false;
}

json ServerSpec::ToJson() const {
  json j = {{"name", name}, {"binary", binary}, {"options", json::object()}};
  if (!description.empty()) {
    j["description"] = description;
  }
  for (const auto& [k, v] : options) {
    j["options"][k] = v;
  }
  if (!env.empty()) {
    j["env"] = env;
  }
  if (!pin_cpus) {
    j["pin_cpus"] = false;
  }
  return j;
}

std::string ServerDigest(const ServerSpec& spec) {
  json j = spec.ToJson();
  j.erase("name");
  j.erase("description");
  return Sha256Hex(j.dump());
}

ServerSpec ReadServerSpec(const json& doc, const std::string& pointer, Diagnostics& diag) {
  ServerSpec spec;
  ObjectReader r(doc, pointer, diag);
  if (r.String("name", &spec.name, true) && !IsValidConfigName(spec.name)) {
    diag.Add(r.PointerOf("name"), "must be 1-64 characters of [A-Za-z0-9_.-]");
  }
  r.String("description", &spec.description, false);
  if (r.String("binary", &spec.binary, true)) {
    if (spec.binary.empty()) {
      diag.Add(r.PointerOf("binary"), "must not be empty");
    } else if (auto bad = FindBadPlaceholder(spec.binary, PlaceholderSet::kServer)) {
      diag.Add(r.PointerOf("binary"), "unknown placeholder " + *bad + " (known: " +
                                          KnownPlaceholders(PlaceholderSet::kServer) + ")");
    }
  }
  if (const json* env = r.Member("env", false)) {
    ReadEnvironment(*env, r.PointerOf("env"), PlaceholderSet::kServer, diag, &spec.env);
  }
  if (const json* opts = r.Member("options", false)) {
    ReadServerOptions(*opts, r.PointerOf("options"), diag, &spec.options);
  }
  r.Bool("pin_cpus", &spec.pin_cpus, false);
  r.Finish();
  return spec;
}

Result<ServerSpec> ParseServerSpec(const json& doc, const std::string& source) {
  Diagnostics diag(source);
  ServerSpec spec = ReadServerSpec(doc, "", diag);
  if (!diag.empty()) {
    return diag.ToStatus();
  }
  return spec;
}

Result<ServerSpec> LoadServerSpec(const std::string& path) {
  KICKOFF_ASSIGN_OR_RETURN(json doc, ReadStrictJsonFile(path));
  return ParseServerSpec(doc, path);
}

}  // namespace kickoff
