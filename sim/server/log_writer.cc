#include "sim/server/log_writer.h"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <random>

namespace kickoff::sim {

void AppendNumber(std::string& out, double v, int decimals) {
  char buf[64];
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) {
    v = 0;  // no "-0"
  }
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  if (ec != std::errc()) {
    out += "0";
    return;
  }
  char* end = p;
  char* dot = std::find(buf, end, '.');
  if (dot != end) {
    while (end > dot + 1 && end[-1] == '0') {
      --end;
    }
    if (end == dot + 1) {
      end = dot;
    }
  }
  out.append(buf, end);
}

void AppendNumbers(std::string& out, std::initializer_list<double> values, int decimals) {
  bool first = true;
  for (double v : values) {
    if (!first) {
      out += ' ';
    }
    first = false;
    AppendNumber(out, v, decimals);
  }
}

LogFile::~LogFile() { Close(); }

bool LogFile::Open(const std::string& path, int level) {
  path_ = path;
  if (level > 0) {
    std::string mode = "wb" + std::to_string(std::min(level, 9));
    gz_ = gzopen(path.c_str(), mode.c_str());
    return gz_ != nullptr;
  }
  plain_ = std::fopen(path.c_str(), "wb");
  return plain_ != nullptr;
}

void LogFile::Write(const std::string& s) {
  if (plain_ != nullptr) {
    std::fwrite(s.data(), 1, s.size(), plain_);
  } else if (gz_ != nullptr) {
    gzwrite(static_cast<gzFile>(gz_), s.data(), static_cast<unsigned>(s.size()));
  }
}

void LogFile::Flush() {
  if (plain_ != nullptr) {
    std::fflush(plain_);
  }
}

void LogFile::Close() {
  if (plain_ != nullptr) {
    std::fclose(plain_);
    plain_ = nullptr;
  }
  if (gz_ != nullptr) {
    gzclose(static_cast<gzFile>(gz_));
    gz_ = nullptr;
  }
}

namespace {

std::string JoinPath(const std::string& dir, const std::string& name) {
  if (dir.empty()) {
    return name;
  }
  return dir.back() == '/' ? dir + name : dir + "/" + name;
}

std::string ParamList(const char* head,
                      const std::vector<std::pair<std::string, std::string>>& params) {
  std::string s = "(";
  s += head;
  for (const auto& [k, v] : params) {
    s += " (" + k + " " + v + ")";
  }
  s += ")\n";
  return s;
}

}  // namespace

std::string LogWriter::Open(const std::vector<std::pair<std::string, std::string>>& server_params,
                            const std::vector<std::pair<std::string, std::string>>& player_params,
                            unsigned player_type_seed) {
  std::error_code ec;
  if (config_.game_logging) {
    std::filesystem::create_directories(config_.game_dir, ec);
    std::string name = config_.game_fixed ? config_.game_fixed_name : "incomplete";
    std::string path =
        JoinPath(config_.game_dir, name + ".rcg" + (config_.game_compression > 0 ? ".gz" : ""));
    if (!rcg_.Open(path, config_.game_compression)) {
      return "cannot open game log " + path;
    }
    std::string head = "ULG" + std::to_string(config_.version) + "\n";
    head += ParamList("server_param", server_params);
    head += ParamList("player_param", player_params);
    // 18 player types: type 0 is the default player; the others are drawn
    // from the hetero seed the way rcssserver varies them (all players of a
    // minisim match keep type 0, as without an online coach).
    std::mt19937 rng(player_type_seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int id = 0; id < kPlayerTypes; ++id) {
      double d_speed = id == 0 ? 0 : u(rng);
      double d_decay = id == 0 ? 0 : u(rng);
      double d_kick = id == 0 ? 0 : u(rng);
      std::string t = "(player_type (id " + std::to_string(id) + ")(player_speed_max ";
      AppendNumber(t, kPlayerSpeedMax, 6);
      t += ")(stamina_inc_max ";
      AppendNumber(t, kStaminaIncMax - 15.0 * d_speed, 6);
      t += ")(player_decay ";
      AppendNumber(t, kPlayerDecay + 0.1 * d_decay, 6);
      t += ")(inertia_moment ";
      AppendNumber(t, kInertiaMoment + 12.5 * d_decay, 6);
      t += ")(dash_power_rate ";
      AppendNumber(t, kDashPowerRate + 0.002 * d_speed, 6);
      t += ")(player_size 0.3)(kickable_margin ";
      AppendNumber(t, kKickableMargin + 0.2 * d_kick, 6);
      t += ")(kick_rand ";
      AppendNumber(t, kKickRand + 0.1 * d_kick, 6);
      t += ")(extra_stamina ";
      AppendNumber(t, 50.0 + 50.0 * d_speed, 6);
      t += ")(effort_max ";
      AppendNumber(t, 1.0 - 0.2 * d_speed, 6);
      t += ")(effort_min ";
      AppendNumber(t, 0.6 - 0.2 * d_speed, 6);
      t += ")(kick_power_rate 0.027)(foul_detect_probability 0.5)(catchable_area_l_stretch 1))\n";
      head += t;
    }
    rcg_.Write(head);
    rcg_.Flush();
  }
  if (config_.text_logging) {
    std::filesystem::create_directories(config_.text_dir, ec);
    std::string name = config_.text_fixed ? config_.text_fixed_name : "incomplete";
    std::string path =
        JoinPath(config_.text_dir, name + ".rcl" + (config_.text_compression > 0 ? ".gz" : ""));
    if (!rcl_.Open(path, config_.text_compression)) {
      return "cannot open text log " + path;
    }
  }
  return "";
}

void LogWriter::WriteTeam(const World& w, const std::string& left, const std::string& right) {
  std::string t = std::string(left.empty() ? "null" : left) + " " +
                  (right.empty() ? "null" : right) + " " + std::to_string(w.score('l')) + " " +
                  std::to_string(w.score('r'));
  if (w.penalties_taken()) {
    const PenaltyScore& l = w.penalties('l');
    const PenaltyScore& r = w.penalties('r');
    t += " " + std::to_string(l.scored) + " " + std::to_string(l.taken - l.scored) + " " +
         std::to_string(r.scored) + " " + std::to_string(r.taken - r.scored);
  }
  if (t != last_team_) {
    last_team_ = t;
    rcg_.Write("(team " + std::to_string(w.time()) + " " + t + ")\n");
  }
}

void LogWriter::WriteStep(const World& w, const std::string& left, const std::string& right) {
  if (!rcg_.is_open() || !w.last_step_logged()) {
    return;
  }
  if (!mode_logged_ || w.mode() != last_mode_) {
    mode_logged_ = true;
    last_mode_ = w.mode();
    rcg_.Write("(playmode " + std::to_string(w.time()) + " " + std::string(PlayModeName(w.mode())) +
               ")\n");
  }
  WriteTeam(w, left, right);

  std::string& s = line_;
  s.clear();
  s += "(show ";
  s += std::to_string(w.time());
  s += " ((b) ";
  const Ball& b = w.ball();
  AppendNumbers(s, {b.pos.x, b.pos.y, b.vel.x, b.vel.y}, 4);
  s += ')';
  const bool v6 = config_.version >= 6;
  char hex[16];
  for (const Player& p : w.players()) {
    s += " ((";
    s += p.side;
    s += ' ';
    s += std::to_string(p.unum);
    s += ") ";
    s += std::to_string(p.type);
    s += ' ';
    if (p.enabled) {
      uint32_t state = uint32_t{kStand} | p.flags | (p.goalie ? uint32_t{kGoalie} : 0u);
      std::snprintf(hex, sizeof hex, "0x%x", state);
      s += hex;
    } else {
      s += '0';
    }
    s += ' ';
    AppendNumbers(s, {p.pos.x, p.pos.y, p.vel.x, p.vel.y}, 4);
    s += ' ';
    AppendNumbers(s, {p.body, p.neck}, 3);
    s += " (v h 90)";
    if (v6) {
      s += " (fp 0 0)";
    }
    s += " (s ";
    AppendNumber(s, p.stamina, 2);
    s += ' ';
    AppendNumbers(s, {p.effort, p.recovery}, 6);
    s += ' ';
    AppendNumber(s, p.capacity, 2);
    s += ") (c";
    const int counters = v6 ? static_cast<int>(kCounterCount) : static_cast<int>(kCounterCount) - 1;
    for (int i = 0; i < counters; ++i) {
      s += ' ';
      s += std::to_string(p.counters[static_cast<size_t>(i)]);
    }
    s += "))";
  }
  s += ")\n";
  rcg_.Write(s);
}

void LogWriter::WriteRecv(const World& w, const std::string& sender, const std::string& message) {
  if (!rcl_.is_open()) {
    return;
  }
  rcl_.Write(std::to_string(w.time()) + "," + std::to_string(w.stoppage()) + "\tRecv " + sender +
             ": " + message + "\n");
}

void LogWriter::WriteReferee(const World& w, int time, const std::string& text) {
  if (!rcl_.is_open()) {
    return;
  }
  rcl_.Write(std::to_string(time) + "," + std::to_string(w.stoppage()) + "\t(referee " + text +
             ")\n");
}

void LogWriter::Flush() {
  rcg_.Flush();
  rcl_.Flush();
}

std::string LogWriter::SideLabel(const World& w, char side, const std::string& name) {
  if (name.empty()) {
    return "null";
  }
  std::string s = name + "_" + std::to_string(w.score(side));
  if (w.score('l') == w.score('r') && w.penalties('l').taken > 0 && w.penalties('r').taken > 0) {
    s += "_" + std::to_string(w.penalties(side).scored);
  }
  return s;
}

std::string LogWriter::FinalName(const std::string& dir, bool fixed, const std::string& fixed_name,
                                 bool dated, const std::string& base, const char* ext,
                                 int compression) const {
  std::string suffix = std::string(ext) + (compression > 0 ? ".gz" : "");
  if (fixed) {
    return JoinPath(dir, fixed_name + suffix);
  }
  std::string date;
  if (dated) {
    char buf[128];
    std::tm tm{};
    localtime_r(&config_.start_time, &tm);
    size_t n = std::strftime(buf, sizeof buf, config_.date_format.c_str(), &tm);
    date.assign(buf, n);
  }
  return JoinPath(dir, date + base + suffix);
}

std::string LogWriter::Finish(const World& w, const std::string& left, const std::string& right) {
  const std::string base = SideLabel(w, 'l', left) + "-vs-" + SideLabel(w, 'r', right);
  std::string final_rcg;
  if (rcg_.is_open()) {
    char date[32];
    std::tm tm{};
    localtime_r(&config_.start_time, &tm);
    std::strftime(date, sizeof date, "%Y%m%d%H%M", &tm);
    rcg_.Write("(msg " + std::to_string(w.time()) + " 1 \"(result " + date + " " + base + ")\")\n");
    last_team_.clear();  // the final team record is always written
    WriteTeam(w, left, right);
    std::string from = rcg_.path();
    rcg_.Close();
    final_rcg = FinalName(config_.game_dir, config_.game_fixed, config_.game_fixed_name,
                          config_.game_dated, base, ".rcg", config_.game_compression);
    if (from != final_rcg) {
      std::error_code ec;
      std::filesystem::rename(from, final_rcg, ec);
    }
  }
  if (rcl_.is_open()) {
    std::string from = rcl_.path();
    rcl_.Close();
    std::string to = FinalName(config_.text_dir, config_.text_fixed, config_.text_fixed_name,
                               config_.text_dated, base, ".rcl", config_.text_compression);
    if (from != to) {
      std::error_code ec;
      std::filesystem::rename(from, to, ec);
    }
  }
  return final_rcg;
}

}  // namespace kickoff::sim
