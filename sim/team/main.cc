// minisim-team: one process playing a whole team against minisim, one UDP
// socket per player (unum 1, the goalie, connects first).
//
//   minisim-team -h HOST -p PORT -t NAME --style STYLE [--seed N]
//                [--no-connect] [--players K] [--crash-after CYCLE]
//                [--hang-after CYCLE] [--fork-grandchild] [--model FILE]
//
// Exits 0 when the server says time_over or falls silent for 5 s, 1 on bad
// arguments or when it cannot connect.
#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/sexp.h"
#include "sim/team/brain.h"
#include "sim/team/world_view.h"

namespace {

using kickoff::sim::kTeamSize;

struct Args {
  std::string host = "127.0.0.1";
  int port = 6000;
  std::string team = "minisim";
  std::string style;
  std::string model;  // a kickoff receiver model of the opponent (cyrus2018)
  uint64_t seed = 1;
  bool no_connect = false;
  int players = kTeamSize;
  long crash_after = -1;
  long hang_after = -1;
  bool fork_grandchild = false;
};

int Usage(const std::string& why) {
  std::cerr
      << "minisim-team: " << why << "\n"
      << "usage: minisim-team -h HOST -p PORT -t NAME --style STYLE [--seed N] [--no-connect]\n"
      << "       [--players K] [--crash-after CYCLE] [--hang-after CYCLE] [--fork-grandchild]\n"
      << "       [--model FILE]\n"
      << "styles:";
  for (const auto& s : kickoff::sim::StyleNames()) {
    std::cerr << " " << s;
  }
  std::cerr << std::endl;
  return 1;
}

bool ParseArgs(int argc, char** argv, Args* a, std::string* err) {
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) {
        *err = k + " needs a value";
        return false;
      }
      *out = argv[++i];
      return true;
    };
    std::string v;
    try {
      if (k == "-h" || k == "--host") {
        if (!value(&a->host)) return false;
      } else if (k == "-p" || k == "--port") {
        if (!value(&v)) return false;
        a->port = std::stoi(v);
      } else if (k == "-P" || k == "--coach-port") {
        if (!value(&v)) return false;  // accepted for start-script compatibility
      } else if (k == "-t" || k == "--teamname") {
        if (!value(&a->team)) return false;
      } else if (k == "--style") {
        if (!value(&a->style)) return false;
      } else if (k == "--seed") {
        if (!value(&v)) return false;
        a->seed = std::stoull(v);
      } else if (k == "--model") {
        if (!value(&a->model)) return false;
      } else if (k == "--no-connect") {
        a->no_connect = true;
      } else if (k == "--players") {
        if (!value(&v)) return false;
        a->players = std::stoi(v);
        if (a->players < 0 || a->players > kTeamSize) {
          *err = "--players takes 0 to 11";
          return false;
        }
      } else if (k == "--crash-after") {
        if (!value(&v)) return false;
        a->crash_after = std::stol(v);
      } else if (k == "--hang-after") {
        if (!value(&v)) return false;
        a->hang_after = std::stol(v);
      } else if (k == "--fork-grandchild") {
        a->fork_grandchild = true;
      } else {
        *err = "unknown argument " + k;
        return false;
      }
    } catch (const std::exception&) {
      *err = "bad value for " + k + ": " + v;
      return false;
    }
  }
  if (a->style.empty()) {
    *err = "--style is required";
    return false;
  }
  return true;
}

// Sleeps until killed, at most `seconds` (a safety net for fault modes).
[[noreturn]] void Linger(int seconds) {
  for (int i = 0; i < seconds * 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::_Exit(0);
}

// The model the team marks with (--model), checked: null without one, or
// when the style does not use it; false when it cannot be read.
bool LoadModel(const Args& args, const kickoff::sim::Style& style,
               std::shared_ptr<kickoff_predict::Model>* out) {
  if (args.model.empty()) {
    if (style.model_marking) {
      std::cerr << "minisim-team: " << style.name
                << " without --model marks like cyrus2017 (no pass prediction)" << std::endl;
    }
    return true;
  }
  auto model = std::make_shared<kickoff_predict::Model>();
  std::string why;
  if (!model->Load(args.model, &why)) {
    std::cerr << "minisim-team: --model: " << why << std::endl;
    return false;
  }
  const int n = model->inputs();
  if (n != 92 && n != 352 && n != 385) {
    std::cerr << "minisim-team: --model: " << args.model << " reads " << n
              << " inputs, not a feature level (92, 352 or 385)" << std::endl;
    return false;
  }
  if (!style.model_marking) {
    std::cerr << "minisim-team: style " << style.name << " does not use --model; ignoring "
              << args.model << std::endl;
    return true;
  }
  std::cerr << "minisim-team: " << style.name << " marks with the " << model->level()
            << " model of " << model->team() << " (" << args.model << ")" << std::endl;
  *out = std::move(model);
  return true;
}

// One player's socket, connected to its own server port once the server
// answered its init; -1 (and why on stderr) when it did not.
int ConnectPlayer(const Args& args, const sockaddr_in& server, int index, char* side) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const std::string init =
      "(init " + args.team + " (version 18)" + (index == 0 ? " (goalie)" : "") + ")";
  char buf[16384];
  for (int attempt = 0; attempt < 50; ++attempt) {
    ::sendto(fd, init.c_str(), init.size() + 1, 0, reinterpret_cast<const sockaddr*>(&server),
             sizeof server);
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) {
      continue;
    }
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n =
        ::recvfrom(fd, buf, sizeof buf - 1, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n <= 0) {
      continue;
    }
    buf[n] = '\0';
    kickoff::SexpCursor c(buf);
    std::string_view s;
    if (!c.Open() || !c.Word("init") || !c.Atom(&s) || (s != "l" && s != "r")) {
      std::cerr << "minisim-team: server refused player " << index + 1 << ": " << buf << std::endl;
      return -1;
    }
    *side = s[0];
    ::connect(fd, reinterpret_cast<sockaddr*>(&from), len);  // the player's own server port
    return fd;
  }
  std::cerr << "minisim-team: no answer from " << args.host << ":" << args.port << std::endl;
  return -1;
}

// The players' sockets, all connected; empty on a failure.
std::vector<int> ConnectTeam(const Args& args, char* side) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(args.host.c_str(), std::to_string(args.port).c_str(), &hints, &res) != 0 ||
      res == nullptr) {
    std::cerr << "minisim-team: cannot resolve " << args.host << std::endl;
    return {};
  }
  sockaddr_in server{};
  std::memcpy(&server, res->ai_addr, sizeof server);
  freeaddrinfo(res);
  std::vector<int> fds;
  for (int i = 0; i < args.players; ++i) {
    const int fd = ConnectPlayer(args, server, i, side);
    if (fd < 0) {
      return {};
    }
    fds.push_back(fd);
  }
  return fds;
}

// The fault modes that act on the game's state: a crash, a hang.
void ActOnFaults(const Args& args, const kickoff::sim::WorldView& view) {
  if (args.crash_after >= 0 && view.time >= args.crash_after) {
    rlimit no_core{0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
    std::abort();
  }
  if (args.hang_after >= 0 && view.time >= args.hang_after) {
    Linger(600);  // sockets stay open, nothing is sent
  }
}

// Plays until time_over or the server's silence; the exit code.
int Play(const Args& args, const std::vector<int>& fds, kickoff::sim::TeamBrain& brain) {
  kickoff::sim::WorldView view;
  std::string last_msg;
  std::array<std::string, kTeamSize> cmds;
  std::vector<pollfd> pfds;
  for (int fd : fds) {
    pfds.push_back({fd, POLLIN, 0});
  }
  char buf[16384];
  auto last_heard = std::chrono::steady_clock::now();
  while (true) {
    if (::poll(pfds.data(), pfds.size(), 1000) <= 0) {
      if (std::chrono::steady_clock::now() - last_heard > std::chrono::seconds(5)) {
        std::cerr << "minisim-team: the server has been silent for 5 s, leaving" << std::endl;
        return 0;
      }
      continue;
    }
    last_heard = std::chrono::steady_clock::now();
    for (size_t i = 0; i < pfds.size(); ++i) {
      // One datagram per readiness (the server sends one a step): poll
      // reports the socket again if another is queued.
      const ssize_t got =
          pfds[i].revents == 0 ? 0 : ::recv(pfds[i].fd, buf, sizeof buf - 1, MSG_DONTWAIT);
      if (got <= 0) {
        continue;
      }
      buf[got] = '\0';
      std::string msg(buf);
      // Every player gets the same state each step: decide once per state.
      if (msg != last_msg) {
        if (!view.Parse(msg)) {
          continue;
        }
        last_msg = msg;
        if (view.mode == kickoff::sim::PlayMode::kTimeOver) {
          return 0;
        }
        ActOnFaults(args, view);
        cmds = brain.Decide(view);
      }
      const std::string out = cmds[i] + "(done)";
      ::send(pfds[i].fd, out.c_str(), out.size() + 1, 0);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  std::string err;
  if (!ParseArgs(argc, argv, &args, &err)) {
    return Usage(err);
  }
  std::optional<kickoff::sim::Style> style = kickoff::sim::FindStyle(args.style);
  if (!style) {
    return Usage("unknown style " + args.style);
  }
  std::shared_ptr<kickoff_predict::Model> model;
  if (!LoadModel(args, *style, &model)) {
    return 1;
  }
  std::signal(SIGPIPE, SIG_IGN);
  if (args.fork_grandchild) {
    // A child that ignores SIGTERM and outlives the team unless its process
    // group is killed: the fault an orchestrator must clean up after.
    if (fork() == 0) {
      std::signal(SIGTERM, SIG_IGN);
      Linger(600);
    }
  }
  if (args.no_connect || args.players == 0) {
    Linger(600);
  }
  char side = 0;
  const std::vector<int> fds = ConnectTeam(args, &side);
  if (fds.empty()) {
    return 1;
  }
  kickoff::sim::TeamBrain brain(*style, side, args.seed);
  if (model) {
    brain.SetModel(model);
  }
  return Play(args, fds, brain);
}
