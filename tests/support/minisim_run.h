// Sim: one minisim match for tests: a server on a free UDP port block, in a
// temporary directory that holds RCSS_CONF_DIR, the logs and every process's
// output, and its teams; everything is killed when the Sim dies.
#ifndef KICKOFF_TESTS_SUPPORT_MINISIM_RUN_H_
#define KICKOFF_TESTS_SUPPORT_MINISIM_RUN_H_

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {

class Sim {
 public:
  Sim();

  // The server's command line: the headless recipe of rcssserver-reference.md
  // §0 on this Sim's ports and directory, then extra (later options win).
  std::vector<std::string> ServerArgs(const std::vector<std::string>& extra) const;

  // Starts the server and waits until it listens; false (with the reason in
  // *why) when it does not come up.
  bool StartServer(const std::vector<std::string>& extra = {}, std::string* why = nullptr);
  Subprocess& StartTeam(const std::string& name, const std::string& style, int seed,
                        const std::vector<std::string>& extra = {});
  // CYRUS2018 (cyrus2018) on the left; once its goalie is in, HELIOS2017
  // (helios2017) on the right.
  void StartTeams(const std::vector<std::string>& left_extra = {},
                  const std::vector<std::string>& right_extra = {});

  std::optional<ExitStatus> WaitServer(std::chrono::milliseconds t) { return server_->Wait(t); }
  Subprocess& server() { return *server_; }
  Subprocess& team(size_t i) { return *teams_.at(i); }
  std::string ServerOut() const;
  std::string ServerErr() const;
  std::string TeamErr(size_t i) const;
  std::string LogDir() const { return dir_.File("logs"); }
  std::string Rcg() const { return FindFile(LogDir(), ".rcg"); }
  std::string Rcl() const { return FindFile(LogDir(), ".rcl"); }
  // Time of the last show in the running log (incomplete.rcg), 0 before any.
  int LastShowTime() const;
  const TempDir& dir() const { return dir_; }
  int port() const { return port_; }

 private:
  TempDir dir_;
  int port_;
  std::unique_ptr<Subprocess> server_;
  std::vector<std::unique_ptr<Subprocess>> teams_;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_MINISIM_RUN_H_
