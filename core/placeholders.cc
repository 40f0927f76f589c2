#include "core/placeholders.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

namespace kickoff {
namespace {

constexpr std::string_view kEnvPrefix = "env:";

bool IsEnvName(std::string_view name) {
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) {
    return false;
  }
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

bool Admits(PlaceholderSet set, const std::string& name) {
  if (name.rfind(kEnvPrefix, 0) == 0) {
    return IsEnvName(std::string_view(name).substr(kEnvPrefix.size()));
  }
  if (set == PlaceholderSet::kServer) {
    return name == "run_dir";
  }
  const auto& known = ArgvPlaceholders();
  return std::find(known.begin(), known.end(), name) != known.end() ||
         (set == PlaceholderSet::kModel && name == "model");
}

Result<std::string> ValueOf(const std::string& name, const ArgvValues& v) {
  if (name.rfind(kEnvPrefix, 0) == 0) {
    const std::string var = name.substr(kEnvPrefix.size());
    const char* value = std::getenv(var.c_str());
    if (value == nullptr) {
      return Status::NotFound("environment variable " + var + " is not set");
    }
    return std::string(value);
  }
  if (name == "host") return v.host;
  if (name == "port") return std::to_string(v.port);
  if (name == "coach_port") return std::to_string(v.coach_port);
  if (name == "olcoach_port") return std::to_string(v.olcoach_port);
  if (name == "team_name") return v.team_name;
  if (name == "seed") return std::to_string(v.seed);
  if (name == "run_dir") return v.run_dir;
  if (name == "side") return v.side;
  if (name == "model") return v.model;
  return std::string();
}

}  // namespace

const std::vector<std::string>& ArgvPlaceholders() {
  static const std::vector<std::string> names = {"host",      "port", "coach_port", "olcoach_port",
                                                 "team_name", "seed", "run_dir",    "side"};
  return names;
}

std::string KnownPlaceholders(PlaceholderSet set) {
  std::vector<std::string> names;
  if (set == PlaceholderSet::kServer) {
    names = {"run_dir"};
  } else {
    names = ArgvPlaceholders();
    if (set == PlaceholderSet::kModel) {
      names.push_back("model");
    }
  }
  names.push_back("env:NAME");
  std::string out;
  for (const auto& n : names) {
    out += (out.empty() ? "{" : ", {") + n + "}";
  }
  return out;
}

std::optional<std::string> FindBadPlaceholder(const std::string& arg, PlaceholderSet set) {
  size_t pos = 0;
  while ((pos = arg.find_first_of("{}", pos)) != std::string::npos) {
    if (arg[pos] == '}') {
      return std::string("}");
    }
    const size_t end = arg.find_first_of("{}", pos + 1);
    if (end == std::string::npos || arg[end] == '{') {
      return std::string("{");
    }
    const std::string name = arg.substr(pos + 1, end - pos - 1);
    if (!Admits(set, name)) {
      return "{" + name + "}";
    }
    pos = end + 1;
  }
  return std::nullopt;
}

std::vector<std::string> EnvPlaceholders(const std::string& arg) {
  std::vector<std::string> names;
  for (size_t pos = 0; (pos = arg.find("{env:", pos)) != std::string::npos;) {
    const size_t end = arg.find('}', pos);
    if (end == std::string::npos) {
      break;
    }
    names.push_back(arg.substr(pos + 5, end - pos - 5));
    pos = end + 1;
  }
  return names;
}

Result<std::string> ExpandPlaceholders(const std::string& arg, const ArgvValues& v) {
  std::string s;
  size_t pos = 0;
  while (true) {
    const size_t open = arg.find('{', pos);
    const size_t close = open == std::string::npos ? open : arg.find('}', open);
    if (close == std::string::npos) {
      s.append(arg, pos);
      return s;
    }
    s.append(arg, pos, open - pos);
    KICKOFF_ASSIGN_OR_RETURN(std::string value, ValueOf(arg.substr(open + 1, close - open - 1), v));
    s += value;
    pos = close + 1;
  }
}

Result<std::vector<std::string>> ExpandArgv(const std::vector<std::string>& argv,
                                            const ArgvValues& v) {
  std::vector<std::string> out;
  out.reserve(argv.size());
  for (const auto& arg : argv) {
    KICKOFF_ASSIGN_OR_RETURN(std::string s, ExpandPlaceholders(arg, v));
    out.push_back(std::move(s));
  }
  return out;
}

void ReadEnvironment(const nlohmann::json& value, const std::string& pointer, PlaceholderSet set,
                     Diagnostics& diag, Environment* out) {
  if (!value.is_object()) {
    diag.Add(pointer, "must be an object of \"NAME\": \"value\"");
    return;
  }
  for (const auto& [name, v] : value.items()) {
    const std::string p = JsonPointerAppend(pointer, name);
    if (!IsEnvName(name)) {
      diag.Add(p, "an environment variable's name is [A-Za-z_][A-Za-z0-9_]*");
      continue;
    }
    if (name == "RCSS_CONF_DIR") {
      diag.Add(p, "is set by the worker to the match's conf directory");
      continue;
    }
    if (!v.is_string()) {
      diag.Add(p, "must be a string");
      continue;
    }
    const std::string& text = v.get_ref<const std::string&>();
    if (auto bad = FindBadPlaceholder(text, set)) {
      diag.Add(p, "unknown placeholder " + *bad + " (known: " + KnownPlaceholders(set) + ")");
      continue;
    }
    (*out)[name] = text;
  }
}

Result<Environment> ExpandEnvironment(const Environment& env, const ArgvValues& v) {
  Environment out;
  for (const auto& [name, value] : env) {
    Result<std::string> s = ExpandPlaceholders(value, v);
    if (!s.ok()) {
      return Status::NotFound("env " + name + ": " + s.status().message());
    }
    out[name] = std::move(s).value();
  }
  return out;
}

}  // namespace kickoff
