// minisim: the rcssserver-compatible stand-in simulator (sim/README.md).
// Exit codes as rcssserver: 1 for a command-line, config, socket or log
// error (and help); 0 for a game over, a handled signal or a synch timeout.
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "sim/server/options.h"
#include "sim/server/server.h"

namespace {

void OnSignal(int) { kickoff::sim::Server::stop_requested = 1; }

}  // namespace

int main(int argc, char** argv) {
  kickoff::sim::Options options;
  if (const char* dir = std::getenv("RCSS_CONF_DIR"); dir != nullptr && *dir != '\0') {
    std::string err = options.ReadConfigDir(dir);
    if (!err.empty()) {
      std::cerr << err << std::endl;
      return 1;
    }
  }
  std::string err = options.ParseCommandLine(std::vector<std::string>(argv + 1, argv + argc));
  if (!err.empty() || options.help_requested()) {
    if (!err.empty()) {
      std::cerr << err << std::endl;
    }
    std::cerr << options.HelpText();
    return 1;
  }
  const long version = options.Int("server::game_log_version");
  if (version != 5 && version != 6) {
    std::cerr << "minisim writes game logs of version 5 and 6 only (server::game_log_version="
              << version << ")" << std::endl;
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    sigaction(sig, &sa, nullptr);
  }
  std::signal(SIGPIPE, SIG_IGN);
  kickoff::sim::Server server(options);
  return server.Run();
}
