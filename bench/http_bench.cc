// kickoffd's memory under bodies it must not take (issue 37): a real
// kickoffd (the built binary, a process of its own) on loopback, and 1,000
// connections without a token or a session, each announcing a 1 MiB body
// (Content-Length: 1048576) to a route that takes none or to a caller not
// yet known (POST /ui/logout, POST /v1/ui/codes, POST /v1/lease, GET
// /v1/health in turn) and sending all of it but the last byte, so that a
// reader of the body would wait, holding the rest. All 1,000 stay open
// while kickoffd's resident set is read from /proc: idle (after a health
// check), the peak (VmHWM) and the peak above idle, and how many
// connections got their answer (a refusal) before the body's end.
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bench/fleet_support.h"
#include "bench/headline.h"

namespace {

using kickoff::bench::Kickoffd;
using kickoff::bench::ReadAll;

constexpr int kConnections = 1000;

// A field of /proc/PID/status in MB.
double StatusMb(pid_t pid, const std::string& field) {
  std::istringstream in(ReadAll("/proc/" + std::to_string(pid) + "/status"));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(field + ":", 0) == 0) {
      return std::stod(line.substr(field.size() + 1)) / 1024.0;
    }
  }
  return 0;
}

int Connect(uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  if (fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  return fd;
}

bool SendAll(int fd, const std::string& bytes) {
  for (size_t at = 0; at < bytes.size();) {
    const ssize_t n = ::send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
    if (n <= 0) {
      return false;
    }
    at += static_cast<size_t>(n);
  }
  return true;
}

// Whether an answer's status line has arrived (within the 5 s timeout).
bool Answered(int fd) {
  char buf[256];
  const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
  return n >= 12 && std::string(buf, 9) == "HTTP/1.1 ";
}

// How many of the connections have an answer's status line within 5 s
// from now, all waited for at once.
int CountAnswered(const std::vector<int>& fds) {
  std::vector<pollfd> waiting;
  for (int fd : fds) {
    waiting.push_back({fd, POLLIN, 0});
  }
  int answered = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!waiting.empty() && std::chrono::steady_clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (::poll(waiting.data(), waiting.size(), static_cast<int>(left.count()) + 1) <= 0) {
      break;
    }
    std::vector<pollfd> still;
    for (const pollfd& p : waiting) {
      if (p.revents == 0) {
        still.push_back(p);
      } else {
        answered += Answered(p.fd) ? 1 : 0;
      }
    }
    waiting = std::move(still);
  }
  return answered;
}

// kickoffd's pid, from its data directory's lock.
pid_t PidOf(const Kickoffd& d) {
  return static_cast<pid_t>(std::atoi(ReadAll(d.dir() / "data" / "kickoffd.lock").c_str()));
}

void UnauthenticatedBodies(benchmark::State& state) {
  kickoff::bench::RaiseOpenFileLimit();
  Kickoffd d(
      std::filesystem::temp_directory_path() / ("kickoff-http-bench-" + std::to_string(::getpid())),
      60);
  if (!d.ok()) {
    state.SkipWithError("kickoffd did not start");
    return;
  }
  const char* routes[][2] = {{"POST", "/ui/logout"},
                             {"POST", "/v1/ui/codes"},
                             {"POST", "/v1/lease"},
                             {"GET", "/v1/health"}};
  const std::string body((1 << 20) - 1, '[');
  double idle = 0, peak = 0;
  int answered = 0, sent = 0;
  for (auto _ : state) {
    const int probe = Connect(d.port());
    (void)SendAll(probe, "GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n");
    (void)Answered(probe);
    ::close(probe);
    idle = StatusMb(PidOf(d), "VmRSS");
    std::vector<int> fds;
    for (int i = 0; i < kConnections; ++i) {
      const int fd = Connect(d.port());
      if (fd < 0) {
        continue;
      }
      fds.push_back(fd);
      const auto& [method, target] = routes[i % 4];
      const std::string head = std::string(method) + " " + target +
                               " HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                               "Content-Length: 1048576\r\n\r\n";
      sent += SendAll(fd, head + body) ? 1 : 0;
    }
    // The answers waited for (at most 5 s) before the peak is read: what the
    // kernel's buffers took from the clients has reached kickoffd by then.
    answered = CountAnswered(fds);
    peak = d.PeakRssMb();
    for (int fd : fds) {
      ::close(fd);
    }
  }
  state.counters["MB idle"] = idle;
  state.counters["MB peak"] = peak;
  state.counters["MB above idle"] = peak - idle;
  state.counters["connections answered before the body's end"] = answered;
  state.counters["bodies sent (all but the last byte)"] = sent;
}
BENCHMARK(UnauthenticatedBodies)
    ->Name("http.unauthenticated_bodies_1000")
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
