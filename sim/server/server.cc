#include "sim/server/server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>

#include "core/sexp.h"
#include "sim/server/protocol.h"

namespace kickoff::sim {
namespace {

using Clock = std::chrono::steady_clock;

bool ValidTeamName(std::string_view n) {
  if (n.empty() || n.size() > 15) {
    return false;
  }
  for (char c : n) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) {
      return false;
    }
  }
  return true;
}

int BindUdp(int port) {
  int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return -1;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);  // all interfaces, as rcssserver
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

long ElapsedMs(Clock::time_point since) {
  return static_cast<long>(
      std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - since).count());
}

}  // namespace

volatile std::sig_atomic_t Server::stop_requested = 0;

Server::Server(const Options& options) : opt_(options), start_time_(std::time(nullptr)) {}

Server::~Server() {
  for (Client& c : clients_) {
    if (c.fd >= 0) {
      ::close(c.fd);
    }
  }
  for (int fd : {init_fd_, coach_fd_, olcoach_fd_}) {
    if (fd >= 0) {
      ::close(fd);
    }
  }
}

bool Server::BindPorts() {
  const int ports[3] = {static_cast<int>(opt_.Int("server::port")),
                        static_cast<int>(opt_.Int("server::coach_port")),
                        static_cast<int>(opt_.Int("server::olcoach_port"))};
  int* fds[3] = {&init_fd_, &coach_fd_, &olcoach_fd_};
  for (int i = 0; i < 3; ++i) {
    *fds[i] = BindUdp(ports[i]);
    if (*fds[i] < 0) {
      std::cerr << "Error initializing sockets: port=" << ports[i] << ". " << std::strerror(errno)
                << std::endl;
      return false;
    }
  }
  return true;
}

// The seeds, printed as rcssserver prints them: the simulator's (given, the
// players', or the start time) and the heterogeneous players'.
Server::Seeds Server::AnnounceSeeds() {
  const long given_seed = opt_.Int("minisim::seed");
  const long player_seed = opt_.Int("player::random_seed");
  Seeds seeds;
  seeds.sim = given_seed >= 0 ? given_seed
                              : (player_seed >= 0 ? player_seed : static_cast<long>(start_time_));
  std::cout << "minisim-" << kMinisimVersion << " (an rcssserver-compatible stand-in of kickoff)\n";
  if (given_seed >= 0 || player_seed >= 0) {
    std::cout << "Using given Simulator Random Seed: " << seeds.sim << "\n";
  } else {
    std::cout << "Simulator Random Seed: " << seeds.sim << "\n";
  }
  if (opt_.Bool("CSVSaver::save")) {
    std::cout << "CSVSaver: Ready\n";
  }
  std::cout << "STDOutSaver: Ready\n";
  seeds.hetero = player_seed >= 0 ? player_seed : seeds.sim;
  if (player_seed >= 0) {
    std::cout << "Using given Hetero Player Seed: " << seeds.hetero << "\n";
  } else {
    std::cout << "Using simulator's random seed as Hetero Player Seed: " << seeds.hetero << "\n";
  }
  std::cout.flush();
  return seeds;
}

void Server::MakeWorld(long sim_seed) {
  const long step = opt_.Int("server::simulator_step");
  const long half_time = opt_.Int("server::half_time");
  world_config_.half_cycles = half_time < 0 ? 0 : static_cast<int>(half_time * 1000 / step);
  world_config_.extra_half_cycles =
      static_cast<int>(opt_.Int("server::extra_half_time") * 1000 / step);
  world_config_.normal_halves = static_cast<int>(opt_.Int("server::nr_normal_halfs"));
  world_config_.extra_halves = static_cast<int>(opt_.Int("server::nr_extra_halfs"));
  world_config_.penalty_shoot_outs = opt_.Bool("server::penalty_shoot_outs");
  world_config_.auto_mode = opt_.Bool("server::auto_mode");
  world_config_.connect_wait = static_cast<int>(opt_.Int("server::connect_wait"));
  world_config_.kick_off_wait = static_cast<int>(opt_.Int("server::kick_off_wait"));
  world_config_.drop_ball_cycles = static_cast<int>(opt_.Int("server::drop_ball_time"));
  world_config_.seed = static_cast<uint64_t>(sim_seed);
  world_ = std::make_unique<World>(world_config_);
}

bool Server::OpenLogs(long hetero_seed) {
  LogConfig lc;
  lc.game_logging = opt_.Bool("server::game_logging");
  lc.text_logging = opt_.Bool("server::text_logging");
  lc.game_dir = opt_.String("server::game_log_dir");
  lc.text_dir = opt_.String("server::text_log_dir");
  lc.game_compression = static_cast<int>(opt_.Int("server::game_log_compression"));
  lc.text_compression = static_cast<int>(opt_.Int("server::text_log_compression"));
  lc.game_fixed = opt_.Bool("server::game_log_fixed");
  lc.text_fixed = opt_.Bool("server::text_log_fixed");
  lc.game_fixed_name = opt_.String("server::game_log_fixed_name");
  lc.text_fixed_name = opt_.String("server::text_log_fixed_name");
  lc.game_dated = opt_.Bool("server::game_log_dated");
  lc.text_dated = opt_.Bool("server::text_log_dated");
  lc.date_format = opt_.String("server::log_date_format");
  lc.version = static_cast<int>(opt_.Int("server::game_log_version"));
  lc.start_time = start_time_;
  log_ = std::make_unique<LogWriter>(lc);
  auto player_params = opt_.Namespace("player");
  for (auto& [k, v] : player_params) {
    if (k == "random_seed") {
      v = std::to_string(hetero_seed);
    }
  }
  const std::string err =
      log_->Open(opt_.Namespace("server"), player_params, static_cast<unsigned>(hetero_seed));
  if (!err.empty()) {
    std::cerr << err << std::endl;
    return false;
  }
  return true;
}

// One step's wait for the clients: the step's length, or in synch mode
// until every player said (done), at most the synch timeout.
Server::Wait Server::WaitForClients(long step_ms, long pre_ms, long synch_timeout) {
  const auto start = Clock::now();
  if (world_->mode() == PlayMode::kBeforeKickOff || !synch_) {
    const long wait = world_->mode() == PlayMode::kBeforeKickOff && synch_ ? pre_ms : step_ms;
    for (long left = wait; left > 0 && !stop_requested; left = wait - ElapsedMs(start)) {
      Poll(static_cast<int>(left));
    }
    return Wait::kStep;
  }
  while (!AllDone() && !stop_requested) {
    const long left = synch_timeout - ElapsedMs(start);
    if (left <= 0) {
      break;
    }
    Poll(static_cast<int>(left));
  }
  if (stop_requested) {
    return Wait::kStopped;
  }
  if (AllDone()) {
    missed_cycles_ = 0;
    return Wait::kStep;
  }
  std::cerr << "Someone missed a cycle at " << world_->time() << std::endl;
  if (++missed_cycles_ > 20) {
    std::cerr << "Waiting too long for clients! Exiting" << std::endl;
    return Wait::kGiveUp;
  }
  return Wait::kStep;
}

int Server::Run() {
  const Seeds seeds = AnnounceSeeds();
  if (!BindPorts()) {
    return 1;
  }
  synch_ = opt_.Bool("server::synch_mode");
  MakeWorld(seeds.sim);
  if (!OpenLogs(seeds.hetero)) {
    return 1;
  }
  std::cout << "Hit CTRL-C to exit" << std::endl;
  const long step_ms = opt_.Int("server::simulator_step") * opt_.Int("server::slow_down_factor");
  const long hang_after = opt_.Int("minisim::hang_after");
  const long crash_after = opt_.Int("minisim::crash_after");
  const long pre_ms = opt_.Int("minisim::pre_kick_off_step_ms");
  const long synch_timeout = opt_.Int("minisim::synch_timeout_ms");
  long game_over_steps = opt_.Int("server::game_over_wait");
  bool announced_end = false;
  bool announced_full = false;
  if (world_config_.auto_mode) {
    std::cout << "Waiting for players to connect" << std::endl;
  }
  while (!stop_requested) {
    if (world_->finished()) {
      if (!announced_end) {
        announced_end = true;
        SendState();  // so that the teams see time_over
        std::cout << "Waiting after end of match" << std::endl;
      }
      if (game_over_steps-- <= 0) {
        return Finalize(false);
      }
      Poll(static_cast<int>(synch_ ? pre_ms : step_ms));
      continue;
    }
    if (hang_after >= 0 && world_->time() >= hang_after) {
      Poll(100);  // a hung simulator: sockets open, no more steps
      continue;
    }
    if (crash_after >= 0 && world_->time() >= crash_after) {
      log_->Flush();
      rlimit no_core{0, 0};
      setrlimit(RLIMIT_CORE, &no_core);
      std::abort();
    }
    if (!announced_full && world_->connected('l') + world_->connected('r') == 2 * kTeamSize) {
      announced_full = true;
      std::cout << "Waiting to kick off" << std::endl;
    }
    SendState();
    const Wait waited = WaitForClients(step_ms, pre_ms, synch_timeout);
    if (waited == Wait::kGiveUp) {
      return Finalize(false);
    }
    if (waited == Wait::kStep) {
      StepWorld();
    }
  }
  return Finalize(true);
}

void Server::Poll(int timeout_ms) {
  std::vector<pollfd> fds;
  fds.reserve(3 + clients_.size());
  fds.push_back({init_fd_, POLLIN, 0});
  fds.push_back({coach_fd_, POLLIN, 0});
  fds.push_back({olcoach_fd_, POLLIN, 0});
  for (const Client& c : clients_) {
    fds.push_back({c.fd, POLLIN, 0});
  }
  int n = ::poll(fds.data(), fds.size(), timeout_ms < 0 ? 0 : timeout_ms);
  if (n <= 0) {
    return;
  }
  if (fds[0].revents != 0) {
    HandleInitPort();
  }
  if (fds[1].revents != 0) {
    HandleCoachPort(coach_fd_, false);
  }
  if (fds[2].revents != 0) {
    HandleCoachPort(olcoach_fd_, true);
  }
  for (size_t i = 3; i < fds.size(); ++i) {
    if (fds[i].revents != 0) {
      HandleClient(clients_[i - 3]);
    }
  }
}

// Long on purpose (about 95 lines): the whole (init ...) handshake of the
// server's port, read and answered in the order rcssserver does it.
void Server::HandleInitPort() {
  char buf[8192];
  while (true) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    ssize_t n =
        ::recvfrom(init_fd_, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      return;
    }
    std::string msg(buf, static_cast<size_t>(n));
    while (!msg.empty() && msg.back() == '\0') {
      msg.pop_back();
    }
    auto reply = [&](const std::string& r) {
      ::sendto(init_fd_, r.c_str(), r.size() + 1, 0, reinterpret_cast<sockaddr*>(&from), len);
    };
    SexpCursor cur(msg);
    std::string_view team;
    if (!cur.Open() || !cur.Word("init")) {
      reply("(error only_init_allowed_on_init_port)");
      continue;
    }
    if (!cur.Atom(&team)) {
      reply("(error illegal_command_form)");
      continue;
    }
    long version = 3;
    bool goalie = false;
    while (cur.Open()) {
      std::string_view key;
      if (cur.Atom(&key) && key == "version") {
        double v;
        if (cur.Number(&v)) {
          version = static_cast<long>(v);
        }
      } else if (key == "goalie") {
        goalie = true;
      }
      while (!cur.PeekClose() && !cur.AtEnd()) {
        cur.Skip();
      }
      cur.Close();
    }
    if (!ValidTeamName(team)) {
      reply("(error illegal_teamname)");
      continue;
    }
    char side = 0;
    if (left_name_ == team) {
      side = 'l';
    } else if (right_name_ == team) {
      side = 'r';
    } else if (left_name_.empty()) {
      side = 'l';
    } else if (right_name_.empty()) {
      side = 'r';
    } else {
      reply("(error no_more_team)");
      continue;
    }
    int unum = world_->Connect(side, goalie);
    if (unum == 0) {
      reply("(error no_more_player_or_goalie_or_illegal_client_version)");
      continue;
    }
    TeamName(side) = std::string(team);
    Client c;
    c.addr = from;
    c.side = side;
    c.unum = unum;
    c.fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_in any{};
    any.sin_family = AF_INET;
    any.sin_addr.s_addr = htonl(INADDR_ANY);
    any.sin_port = 0;
    if (c.fd < 0 || ::bind(c.fd, reinterpret_cast<sockaddr*>(&any), sizeof any) != 0 ||
        ::connect(c.fd, reinterpret_cast<sockaddr*>(&from), len) != 0) {
      std::cerr << "cannot open a socket for " << team << " " << unum << ": "
                << std::strerror(errno) << std::endl;
      if (c.fd >= 0) {
        ::close(c.fd);
      }
      world_->Disable(side, unum);
      continue;
    }
    std::string r = "(init " + std::string(1, side) + " " + std::to_string(unum) + " " +
                    std::string(PlayModeName(world_->mode())) + ")";
    ::send(c.fd, r.c_str(), r.size() + 1, 0);
    log_->WriteRecv(*world_, std::string(team) + "_" + std::to_string(unum), msg);
    std::cout << "A new (v" << version << ") player (" << team << " " << unum << ") connected."
              << std::endl;
    clients_.push_back(c);
  }
}

void Server::HandleCoachPort(int fd, bool online) {
  char buf[8192];
  while (true) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    ssize_t n = ::recvfrom(fd, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      return;
    }
    std::string msg(buf, static_cast<size_t>(n));
    std::string reply;
    SexpCursor cur(msg);
    if (cur.Open() && cur.Word("init")) {
      if (online) {
        std::string_view team;
        cur.Atom(&team);
        if (team == left_name_ && !left_name_.empty()) {
          reply = "(init l ok)";
        } else if (team == right_name_ && !right_name_.empty()) {
          reply = "(init r ok)";
        } else {
          reply = "(error no_such_team)";
        }
      } else {
        reply = "(init ok)";
      }
    } else {
      reply = "(error unknown_command)";  // minisim's coaches only connect
    }
    ::sendto(fd, reply.c_str(), reply.size() + 1, 0, reinterpret_cast<sockaddr*>(&from), len);
  }
}

void Server::HandleClient(Client& c) {
  // One datagram per readiness: poll reports the socket again while more
  // are queued, and a player sends one a cycle, so this saves the recv that
  // would only say EAGAIN.
  char buf[8192];
  ssize_t n = ::recv(c.fd, buf, sizeof buf - 1, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == ECONNREFUSED && world_->player(c.side, c.unum).enabled) {
      std::cout << "A player disconnected : (" << TeamName(c.side) << " " << c.unum << ")"
                << std::endl;
      world_->Disable(c.side, c.unum);
    }
    return;
  }
  std::string msg(buf, static_cast<size_t>(n));
  while (!msg.empty() && msg.back() == '\0') {
    msg.pop_back();
  }
  if (!world_->player(c.side, c.unum).enabled) {
    return;
  }
  log_->WriteRecv(*world_, TeamName(c.side) + "_" + std::to_string(c.unum), msg);
  ParseCommands(c, msg);
}

void Server::ParseCommands(Client& c, const std::string& msg) {
  const PlayerDatagram d = ParsePlayerDatagram(msg, c.side);
  for (const Command& cmd : d.commands) {
    world_->Queue(c.side, c.unum, cmd);
  }
  if (d.done) {
    c.awaiting_done = false;
  }
  if (d.error) {
    std::cerr << "Error parsing >" << msg << "<" << std::endl;
  }
  if (d.bye) {
    std::cout << "A player disconnected : (" << TeamName(c.side) << " " << c.unum << ")"
              << std::endl;
    world_->Disable(c.side, c.unum);
    c.awaiting_done = false;
  }
}

void Server::SendState() {
  WriteFullState(*world_, &state_msg_);
  const std::string& s = state_msg_;
  for (Client& c : clients_) {
    if (!world_->player(c.side, c.unum).enabled) {
      c.awaiting_done = false;
      continue;
    }
    ssize_t n = ::send(c.fd, s.c_str(), s.size() + 1, 0);
    if (n < 0 && errno == ECONNREFUSED) {
      std::cout << "A player disconnected : (" << TeamName(c.side) << " " << c.unum << ")"
                << std::endl;
      world_->Disable(c.side, c.unum);
      c.awaiting_done = false;
      continue;
    }
    c.awaiting_done = true;
  }
}

bool Server::AllDone() const {
  for (const Client& c : clients_) {
    if (c.awaiting_done && world_->player(c.side, c.unum).enabled) {
      return false;
    }
  }
  return true;
}

void Server::StepWorld() {
  const PlayMode before = world_->mode();
  world_->Step();
  LogEvents();
  if (world_->mode() != before) {
    if (world_->mode() == PlayMode::kKickOffL) {
      std::cout << "Kick_off_left" << std::endl;
    } else if (world_->mode() == PlayMode::kKickOffR) {
      std::cout << "Kick_off_right" << std::endl;
    }
  }
  log_->WriteStep(*world_, left_name_, right_name_);
  log_->Flush();
}

void Server::LogEvents() {
  for (const RefereeEvent& e : world_->TakeEvents()) {
    log_->WriteReferee(*world_, e.time, e.text);
  }
}

int Server::Finalize(bool killed) {
  if (killed) {
    std::cout << "Server Killed. Exiting..." << std::endl;
  } else {
    std::cout << "Game Over. Exiting..." << std::endl;
  }
  LogEvents();
  log_->Finish(*world_, left_name_, right_name_);

  char when[64];
  std::tm tm{};
  localtime_r(&start_time_, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", &tm);
  const World& w = *world_;
  const bool pens = w.penalties_taken();
  if (opt_.Bool("CSVSaver::save")) {
    const std::string path = opt_.String("CSVSaver::filename");
    bool exists = std::ifstream(path).good();
    std::ofstream csv(path, std::ios::app);
    if (!exists) {
      csv << "time, left team, right team, left coach, right coach, left score, right score, "
             "left pen taken, right pen taken, left pen score, right pen score, cointoss\n";
    }
    auto name = [](const std::string& n) {
      return n.empty() ? std::string("NULL") : "\"" + n + "\"";
    };
    csv << when << ", " << name(left_name_) << ", " << name(right_name_) << ", NULL, NULL, "
        << w.score('l') << ", " << w.score('r') << ", ";
    if (pens) {
      csv << w.penalties('l').taken << ", " << w.penalties('r').taken << ", "
          << w.penalties('l').scored << ", " << w.penalties('r').scored;
    } else {
      csv << "NULL, NULL, NULL, NULL";
    }
    csv << ", NULL\n";
  }
  std::cout << "\nGame Results:\n"
            << when << "\n'" << left_name_ << "' vs '" << right_name_ << "'\n"
            << "Score: " << w.score('l') << " - " << w.score('r') << "\n";
  if (pens) {
    std::cout << "Penalties: " << w.penalties('l').scored << " (" << w.penalties('l').taken
              << ") - " << w.penalties('r').scored << " (" << w.penalties('r').taken << ")\n";
  }
  std::cout.flush();
  return 0;
}

}  // namespace kickoff::sim
