// LogWriter: minisim's game log (.rcg, text v5 or v6) and text log (.rcl),
// written as rcssserver writes them (rcssserver-reference.md §2.8, §3, §4):
// `incomplete.rcg` / `incomplete.rcl` while the match runs, flushed every
// cycle (plain files), renamed at the end by rcssserver's rule.
#ifndef KICKOFF_SIM_SERVER_LOG_WRITER_H_
#define KICKOFF_SIM_SERVER_LOG_WRITER_H_

#include <cstdio>
#include <ctime>
#include <initializer_list>
#include <string>
#include <vector>

#include "sim/server/world.h"

namespace kickoff::sim {

// One output file, plain or gzip-compressed.
class LogFile {
 public:
  LogFile() = default;
  ~LogFile();
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;

  // level 0 = plain; 1-9 = gzip at that level.
  bool Open(const std::string& path, int level);
  void Write(const std::string& s);
  void Flush();
  void Close();
  bool is_open() const { return plain_ != nullptr || gz_ != nullptr; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* plain_ = nullptr;
  void* gz_ = nullptr;  // gzFile
};

struct LogConfig {
  bool game_logging = true;
  bool text_logging = true;
  std::string game_dir = "./";
  std::string text_dir = "./";
  int game_compression = 0;
  int text_compression = 0;
  bool game_fixed = false;
  bool text_fixed = false;
  std::string game_fixed_name = "rcssserver";
  std::string text_fixed_name = "rcssserver";
  bool game_dated = true;
  bool text_dated = true;
  std::string date_format = "%Y%m%d%H%M%S-";
  int version = 6;
  std::time_t start_time = 0;
};

class LogWriter {
 public:
  explicit LogWriter(LogConfig config) : config_(std::move(config)) {}

  // Opens both logs and writes the header records. "" or the error.
  std::string Open(const std::vector<std::pair<std::string, std::string>>& server_params,
                   const std::vector<std::pair<std::string, std::string>>& player_params,
                   unsigned player_type_seed);

  // Records of one simulation step: playmode and team changes, then the show.
  void WriteStep(const World& world, const std::string& left_name, const std::string& right_name);
  // A received player message, for the .rcl.
  void WriteRecv(const World& world, const std::string& sender, const std::string& message);
  void WriteReferee(const World& world, int time, const std::string& text);
  // Flushes plain logs (every cycle, as rcssserver does).
  void Flush();
  // Writes the result msg and final team record, closes and renames both logs.
  // Returns the final .rcg path ("" without a game log).
  std::string Finish(const World& world, const std::string& left_name,
                     const std::string& right_name);

  // "NAME_SCORE[_PEN]" or "null", as in the file name and the result msg.
  static std::string SideLabel(const World& world, char side, const std::string& name);

 private:
  void WriteTeam(const World& world, const std::string& left, const std::string& right);
  std::string FinalName(const std::string& dir, bool fixed, const std::string& fixed_name,
                        bool dated, const std::string& base, const char* ext,
                        int compression) const;

  LogConfig config_;
  LogFile rcg_;
  LogFile rcl_;
  bool mode_logged_ = false;
  PlayMode last_mode_ = PlayMode::kBeforeKickOff;
  std::string last_team_;
  std::string line_;  // reused buffer
};

// Appends v with at most `decimals` decimals, trailing zeros removed.
void AppendNumber(std::string& out, double v, int decimals);
// AppendNumber for each value, separated by single spaces.
void AppendNumbers(std::string& out, std::initializer_list<double> values, int decimals);

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_SERVER_LOG_WRITER_H_
