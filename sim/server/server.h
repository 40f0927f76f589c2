// Server: minisim's process, towards the programs around it an rcssserver:
// it binds the player, coach and online-coach UDP ports, takes player
// connections with a dedicated reply port each, sends every player a full
// state each cycle, steps the World (in synch mode as soon as every player
// said (done)), writes the logs and results, and handles signals and the
// auto_mode exit. See sim/README.md for the protocol.
#ifndef KICKOFF_SIM_SERVER_SERVER_H_
#define KICKOFF_SIM_SERVER_SERVER_H_

#include <netinet/in.h>

#include <array>
#include <csignal>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "sim/server/log_writer.h"
#include "sim/server/options.h"
#include "sim/server/world.h"

namespace kickoff::sim {

class Server {
 public:
  explicit Server(const Options& options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Runs the match to its end; returns the process exit code.
  int Run();

  // Set by the signal handler: finish the logs and exit 0.
  static volatile std::sig_atomic_t stop_requested;

 private:
  struct Client {
    int fd = -1;
    sockaddr_in addr{};
    char side = 0;
    int unum = 0;
    bool awaiting_done = false;
  };

  struct Seeds {
    long sim = 0;
    long hetero = 0;
  };
  Seeds AnnounceSeeds();
  void MakeWorld(long sim_seed);
  bool OpenLogs(long hetero_seed);
  enum class Wait { kStep, kStopped, kGiveUp };  // kGiveUp: too many steps missed in a row
  Wait WaitForClients(long step_ms, long pre_ms, long synch_timeout);
  bool BindPorts();
  void Poll(int timeout_ms);
  void HandleInitPort();
  void HandleCoachPort(int fd, bool online);
  void HandleClient(Client& c);
  void ParseCommands(Client& c, const std::string& msg);
  void SendState();
  bool AllDone() const;
  void StepWorld();
  void LogEvents();
  int Finalize(bool killed);
  std::string& TeamName(char side) { return side == 'l' ? left_name_ : right_name_; }

  const Options& opt_;
  WorldConfig world_config_;
  std::unique_ptr<World> world_;
  std::unique_ptr<LogWriter> log_;
  std::time_t start_time_;
  int init_fd_ = -1;
  int coach_fd_ = -1;
  int olcoach_fd_ = -1;
  std::vector<Client> clients_;
  std::string left_name_;
  std::string right_name_;
  bool synch_ = false;
  int missed_cycles_ = 0;
  std::string state_msg_;
};

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_SERVER_SERVER_H_
