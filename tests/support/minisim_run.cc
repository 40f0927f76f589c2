#include "tests/support/minisim_run.h"

#include <fstream>

namespace kickoff::testing {

using namespace std::chrono_literals;

Sim::Sim() : port_(FreeUdpPortBlock()) {}

std::vector<std::string> Sim::ServerArgs(const std::vector<std::string>& extra) const {
  std::vector<std::string> a = {
      BinaryPath("minisim"),
      "server::port=" + std::to_string(port_),
      "server::coach_port=" + std::to_string(port_ + 1),
      "server::olcoach_port=" + std::to_string(port_ + 2),
      "server::auto_mode=true",
      "server::synch_mode=true",
      "server::connect_wait=600",
      "server::kick_off_wait=20",
      "server::game_over_wait=1",
      "server::nr_extra_halfs=0",
      "server::penalty_shoot_outs=false",
      "server::game_log_dir='" + LogDir() + "'",
      "server::text_log_dir='" + LogDir() + "'",
      "player::random_seed=7",
      "CSVSaver::save=true",
      "CSVSaver::filename='" + dir_.File("results.csv") + "'",
  };
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

bool Sim::StartServer(const std::vector<std::string>& extra, std::string* why) {
  server_ = std::make_unique<Subprocess>(
      ServerArgs(extra), dir_.path(), dir_.File("server.out"), dir_.File("server.err"),
      std::map<std::string, std::string>{{"RCSS_CONF_DIR", dir_.File("conf")}});
  bool up = WaitFor(
      [&] {
        return ServerOut().find("Hit CTRL-C to exit") != std::string::npos || !server_->Running();
      },
      10s);
  if (!up || !server_->Running()) {
    if (why != nullptr) {
      *why = "minisim did not start: " + ServerErr();
    }
    return false;
  }
  return true;
}

Subprocess& Sim::StartTeam(const std::string& name, const std::string& style, int seed,
                           const std::vector<std::string>& extra) {
  std::vector<std::string> a = {BinaryPath("minisim-team"),
                                "-h",
                                "127.0.0.1",
                                "-p",
                                std::to_string(port_),
                                "-t",
                                name,
                                "--style",
                                style,
                                "--seed",
                                std::to_string(seed)};
  a.insert(a.end(), extra.begin(), extra.end());
  std::string tag = "team" + std::to_string(teams_.size());
  teams_.push_back(std::make_unique<Subprocess>(a, dir_.path(), dir_.File(tag + ".out"),
                                                dir_.File(tag + ".err")));
  return *teams_.back();
}

void Sim::StartTeams(const std::vector<std::string>& left_extra,
                     const std::vector<std::string>& right_extra) {
  StartTeam("CYRUS2018", "cyrus2018", 1, left_extra);
  WaitFor([&] { return ServerOut().find("(CYRUS2018 1) connected") != std::string::npos; }, 5s);
  StartTeam("HELIOS2017", "helios2017", 2, right_extra);
}

std::string Sim::ServerOut() const { return ReadFile(dir_.File("server.out")); }
std::string Sim::ServerErr() const { return ReadFile(dir_.File("server.err")); }
std::string Sim::TeamErr(size_t i) const {
  return ReadFile(dir_.File("team" + std::to_string(i) + ".err"));
}

int Sim::LastShowTime() const {
  std::ifstream in(LogDir() + "/incomplete.rcg");
  std::string line;
  int last = 0;
  while (std::getline(in, line)) {
    if (line.rfind("(show ", 0) == 0) {
      last = std::atoi(line.c_str() + 6);
    }
  }
  return last;
}

}  // namespace kickoff::testing
