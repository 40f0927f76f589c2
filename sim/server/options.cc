#include "sim/server/options.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/sexp.h"

namespace kickoff::sim {
namespace {

bool ParseBool(std::string v, bool* out) {
  std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return std::tolower(c); });
  if (v == "true" || v == "on" || v == "1") {
    *out = true;
    return true;
  }
  if (v == "false" || v == "off" || v == "0") {
    *out = false;
    return true;
  }
  return false;
}

bool IsKnownNamespace(const std::string& ns) {
  return ns == "server" || ns == "player" || ns == "CSVSaver" || ns == "minisim";
}

std::string ReadWholeFile(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Removes # and // line comments and /* */ block comments outside quotes.
std::string StripComments(const std::string& text) {
  std::string out;
  char quote = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (quote != 0) {
      out += c;
      if (c == quote) {
        quote = 0;
      }
      continue;
    }
    if (c == '\'' || c == '"') {
      quote = c;
      out += c;
    } else if (c == '#' || (c == '/' && i + 1 < text.size() && text[i + 1] == '/')) {
      while (i < text.size() && text[i] != '\n') {
        ++i;
      }
      out += '\n';
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      size_t end = text.find("*/", i + 2);
      i = end == std::string::npos ? text.size() : end + 1;
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

void Options::Define(const std::string& name, Type type, const std::string& value) {
  options_[name] = Option{type, value, false};
}

// Long on purpose: the table of every option minisim knows, one line each.
Options::Options() {
  using T = Type;
  // server:: options an orchestrator passes, and the constants minisim uses
  // (accepted so that rcssserver command lines work; the physics constants
  // are fixed at rcssserver's defaults).
  const std::vector<std::tuple<std::string, T, std::string>> defs = {
      {"server::port", T::kInt, "6000"},
      {"server::coach_port", T::kInt, "6001"},
      {"server::olcoach_port", T::kInt, "6002"},
      {"server::auto_mode", T::kBool, "0"},
      {"server::synch_mode", T::kBool, "0"},
      {"server::connect_wait", T::kInt, "300"},
      {"server::kick_off_wait", T::kInt, "100"},
      {"server::game_over_wait", T::kInt, "100"},
      {"server::half_time", T::kInt, "300"},
      {"server::extra_half_time", T::kInt, "100"},
      {"server::nr_normal_halfs", T::kInt, "2"},
      {"server::nr_extra_halfs", T::kInt, "2"},
      {"server::penalty_shoot_outs", T::kBool, "1"},
      {"server::golden_goal", T::kBool, "0"},
      {"server::game_logging", T::kBool, "1"},
      {"server::text_logging", T::kBool, "1"},
      {"server::game_log_dir", T::kString, "./"},
      {"server::text_log_dir", T::kString, "./"},
      {"server::game_log_compression", T::kInt, "0"},
      {"server::text_log_compression", T::kInt, "0"},
      {"server::game_log_fixed", T::kBool, "0"},
      {"server::text_log_fixed", T::kBool, "0"},
      {"server::game_log_fixed_name", T::kString, "rcssserver"},
      {"server::text_log_fixed_name", T::kString, "rcssserver"},
      {"server::game_log_dated", T::kBool, "1"},
      {"server::text_log_dated", T::kBool, "1"},
      {"server::log_date_format", T::kString, "%Y%m%d%H%M%S-"},
      {"server::game_log_version", T::kInt, "6"},
      {"server::record_messages", T::kBool, "0"},
      {"server::simulator_step", T::kInt, "100"},
      {"server::synch_offset", T::kInt, "60"},
      {"server::synch_micro_sleep", T::kInt, "1"},
      {"server::slow_down_factor", T::kInt, "1"},
      {"server::verbose", T::kBool, "0"},
      {"server::coach", T::kBool, "0"},
      {"server::coach_w_referee", T::kBool, "0"},
      {"server::fullstate_l", T::kBool, "0"},
      {"server::fullstate_r", T::kBool, "0"},
      {"server::keepaway", T::kBool, "0"},
      {"server::max_monitors", T::kInt, "-1"},
      {"server::team_l_start", T::kString, ""},
      {"server::team_r_start", T::kString, ""},
      {"server::fixed_teamname_l", T::kString, ""},
      {"server::fixed_teamname_r", T::kString, ""},
      {"server::start_goal_l", T::kInt, "0"},
      {"server::start_goal_r", T::kInt, "0"},
      {"server::drop_ball_time", T::kInt, "100"},
      {"server::ball_size", T::kDouble, "0.085"},
      {"server::ball_decay", T::kDouble, "0.94"},
      {"server::ball_speed_max", T::kDouble, "3"},
      {"server::ball_accel_max", T::kDouble, "2.7"},
      {"server::ball_rand", T::kDouble, "0.05"},
      {"server::player_size", T::kDouble, "0.3"},
      {"server::player_decay", T::kDouble, "0.4"},
      {"server::player_speed_max", T::kDouble, "1.05"},
      {"server::player_accel_max", T::kDouble, "1"},
      {"server::player_rand", T::kDouble, "0.1"},
      {"server::inertia_moment", T::kDouble, "5"},
      {"server::kickable_margin", T::kDouble, "0.7"},
      {"server::kick_power_rate", T::kDouble, "0.027"},
      {"server::kick_rand", T::kDouble, "0.1"},
      {"server::dash_power_rate", T::kDouble, "0.006"},
      {"server::maxpower", T::kDouble, "100"},
      {"server::minpower", T::kDouble, "-100"},
      {"server::stamina_max", T::kDouble, "8000"},
      {"server::stamina_inc_max", T::kDouble, "45"},
      {"server::stamina_capacity", T::kDouble, "130600"},
      {"server::goal_width", T::kDouble, "14.02"},
      {"server::catchable_area_l", T::kDouble, "1.2"},
      {"server::catchable_area_w", T::kDouble, "1"},
      {"server::catch_ban_cycle", T::kInt, "5"},
      {"server::visible_angle", T::kDouble, "90"},
      {"server::tackle_dist", T::kDouble, "2"},
      {"server::tackle_cycles", T::kInt, "10"},
      {"server::version", T::kString, kMinisimVersion},
      {"player::random_seed", T::kInt, "-1"},
      {"player::player_types", T::kInt, "18"},
      {"player::subs_max", T::kInt, "3"},
      {"player::pt_max", T::kInt, "1"},
      {"player::allow_mult_default_type", T::kBool, "0"},
      {"player::version", T::kString, kMinisimVersion},
      {"CSVSaver::save", T::kBool, "0"},
      {"CSVSaver::filename", T::kString, "rcssserver.csv"},
      {"CSVSaver::version", T::kString, kMinisimVersion},
      // minisim's own: seeds and faults for tests.
      {"minisim::seed", T::kInt, "-1"},
      {"minisim::hang_after", T::kInt, "-1"},
      {"minisim::crash_after", T::kInt, "-1"},
      {"minisim::pre_kick_off_step_ms", T::kInt, "10"},
      {"minisim::synch_timeout_ms", T::kInt, "1250"},
  };
  for (const auto& [name, type, value] : defs) {
    Define(name, type, value);
  }
}

std::string Options::Assign(const std::string& name, const std::string& value, bool quoted) {
  auto sep = name.find("::");
  if (sep == std::string::npos) {
    return "'" + name + "' is not an option (options look like server::port=6000)";
  }
  std::string ns = name.substr(0, sep);
  if (!IsKnownNamespace(ns)) {
    return "";  // rcssserver ignores unknown namespaces
  }
  auto it = options_.find(name);
  if (it == options_.end()) {
    return "'" + ns + "' has no parameter called '" + name.substr(sep + 2) + "'";
  }
  Option& o = it->second;
  switch (o.type) {
    case Type::kBool: {
      bool b;
      if (quoted || !ParseBool(value, &b)) {
        return "'" + name + "' expects a boolean, got '" + value + "'";
      }
      o.value = b ? "1" : "0";
      break;
    }
    case Type::kInt: {
      long v;
      SexpCursor c(value);
      if (quoted || !c.Int(&v) || !c.AtEnd()) {
        return "'" + name + "' expects an integer, got '" + value + "'";
      }
      o.value = std::to_string(v);
      break;
    }
    case Type::kDouble: {
      double v;
      if (quoted || !SexpCursor::ParseDouble(value, &v)) {
        return "'" + name + "' expects a number, got '" + value + "'";
      }
      o.value = value;
      break;
    }
    case Type::kString: {
      // Unquoted strings that start like a number or a boolean are refused,
      // as rcssserver's parser does (reference §1.1).
      if (!quoted) {
        bool b;
        if (!value.empty() &&
            (std::isdigit(static_cast<unsigned char>(value[0])) || ParseBool(value, &b))) {
          return "parse error in '" + name + "=" + value + "': quote string values";
        }
      }
      o.value = value;
      break;
    }
  }
  o.set = true;
  return "";
}

std::string Options::Parse(const std::string& raw, const std::string& base_dir, int depth) {
  if (depth > 8) {
    return "include nesting is too deep";
  }
  const std::string text = StripComments(raw);
  size_t i = 0;
  auto skip_space = [&] {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) {
      ++i;
    }
  };
  while (true) {
    skip_space();
    if (i >= text.size()) {
      return "";
    }
    while (i < text.size() && text[i] == '-') {
      ++i;
    }
    size_t start = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])) &&
           text[i] != '=') {
      ++i;
    }
    std::string key = text.substr(start, i - start);
    if (key == "help" || (key.size() > 6 && key.substr(key.size() - 6) == "::help")) {
      help_ = true;
      continue;
    }
    skip_space();
    if (i >= text.size() || text[i] != '=') {
      return "'=' expected after '" + key + "'";
    }
    ++i;
    skip_space();
    std::string value;
    bool quoted = false;
    if (i < text.size() && (text[i] == '\'' || text[i] == '"')) {
      char q = text[i];
      size_t end = text.find(q, i + 1);
      if (end == std::string::npos) {
        return "unterminated quote in the value of '" + key + "'";
      }
      value = text.substr(i + 1, end - i - 1);
      quoted = true;
      i = end + 1;
    } else {
      size_t vs = i;
      while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) {
        ++i;
      }
      value = text.substr(vs, i - vs);
    }
    if (value.empty() && !quoted) {
      return "a value is expected after '" + key + "='";
    }
    if (key == "include") {
      std::filesystem::path p(value);
      if (p.is_relative() && !base_dir.empty()) {
        p = std::filesystem::path(base_dir) / p;
      }
      bool ok;
      std::string inc = ReadWholeFile(p.string(), &ok);
      if (!ok) {
        return "cannot read include file " + p.string();
      }
      std::string err = Parse(inc, p.parent_path().string(), depth + 1);
      if (!err.empty()) {
        return p.string() + ": " + err;
      }
      continue;
    }
    std::string err = Assign(key, value, quoted);
    if (!err.empty()) {
      return err;
    }
  }
}

std::string Options::ParseCommandLine(const std::vector<std::string>& args) {
  std::string joined;
  for (const auto& a : args) {
    joined += a;
    joined += ' ';
  }
  return Parse(joined, "", 0);
}

std::string Options::ReadConfigDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  for (const char* ns : {"server", "player", "CSVSaver"}) {
    std::string path = dir + "/" + ns + ".conf";
    bool ok;
    std::string text = ReadWholeFile(path, &ok);
    if (!ok) {
      std::ofstream out(path);
      out << "# " << ns << ".conf written by minisim " << kMinisimVersion << "\n"
          << ns << "::version = '" << kMinisimVersion << "'\n";
      if (!out) {
        return "cannot create configuration file " + path;
      }
      continue;
    }
    std::string err = Parse(text, dir, 0);
    if (!err.empty()) {
      return path + ": " + err;
    }
    if (String(std::string(ns) + "::version") != kMinisimVersion) {
      return "Version mismatched in the configuration file. You need to regenerate " + path +
             " or set '" + ns + "::version' to '" + kMinisimVersion + "'";
    }
  }
  return "";
}

std::string Options::HelpText() const {
  std::string out = "Usage: minisim [[-[-]]namespace::option=value] [[-[-]]include=file]\n";
  for (const auto& [name, o] : options_) {
    out += "  " + name + " (default " + o.value + ")\n";
  }
  return out;
}

bool Options::Bool(const std::string& name) const { return options_.at(name).value == "1"; }
long Options::Int(const std::string& name) const { return std::stol(options_.at(name).value); }
double Options::Double(const std::string& name) const { return std::stod(options_.at(name).value); }
std::string Options::String(const std::string& name) const { return options_.at(name).value; }
bool Options::WasSet(const std::string& name) const { return options_.at(name).set; }

std::vector<std::pair<std::string, std::string>> Options::Namespace(const std::string& ns) const {
  std::vector<std::pair<std::string, std::string>> out;
  std::string prefix = ns + "::";
  for (const auto& [name, o] : options_) {
    if (name.compare(0, prefix.size(), prefix) == 0) {
      std::string v = o.type == Type::kString ? "\"" + o.value + "\"" : o.value;
      out.emplace_back(name.substr(prefix.size()), v);
    }
  }
  return out;
}

}  // namespace kickoff::sim
