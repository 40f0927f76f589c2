// An in-process kickoffd for the HTTP fuzz targets: a real HttpServer and
// Coordinator (SQLite in a temporary directory) on loopback in this process,
// so that the sanitizers watch them, with the token "fuzz-token".
// SendConnection() sends bytes as one connection, half-closes it, and reads
// until the server closes; a server that neither answers nor closes within
// 5 s aborts (a hung request).
#ifndef KICKOFF_TESTS_FUZZ_FUZZ_DAEMON_H_
#define KICKOFF_TESTS_FUZZ_FUZZ_DAEMON_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "core/clock.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/http_server.h"

namespace kickoff::fuzz {

struct FuzzDaemon {
  std::string dir;
  std::unique_ptr<kickoff::orchestrator::Coordinator> coordinator;
  boost::asio::io_context io;
  std::unique_ptr<kickoff::orchestrator::HttpServer> server;
  std::thread thread;
};

inline FuzzDaemon* g_daemon = nullptr;

inline void StartFuzzDaemon() {
  auto* d = new FuzzDaemon;
  char tmpl[] = "/tmp/kickoff-fuzz-http-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) {
    std::abort();
  }
  d->dir = tmpl;
  kickoff::orchestrator::CoordinatorOptions options;
  options.max_upload_bytes = 1 << 20;
  // A submission is stored while other requests wait; under the sanitizers a
  // 100,000-match batch (the default cap) would hold the daemon for minutes,
  // past the 5 s in which every input must be answered.
  options.max_batch_matches = 100;
  auto c = kickoff::orchestrator::Coordinator::Open(d->dir, options);
  if (!c.ok()) {
    std::abort();
  }
  d->coordinator = std::move(c).value();
  kickoff::orchestrator::HttpLimits limits;
  limits.idle_timeout = std::chrono::seconds(5);
  d->server = std::make_unique<kickoff::orchestrator::HttpServer>(d->io, *d->coordinator,
                                                                  "fuzz-token", NowMs, limits);
  if (!d->server->Listen("127.0.0.1", 0).ok()) {
    std::abort();
  }
  d->server->Start();
  d->thread = std::thread([d] { d->io.run(); });
  d->thread.detach();  // runs until the process ends
  g_daemon = d;
  std::atexit([] { std::filesystem::remove_all(g_daemon->dir); });
}

inline void SendConnection(const uint8_t* data, size_t size) {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(g_daemon->server->port());
  // libFuzzer's SIGALRM (its -timeout watch) interrupts blocking socket calls
  // with EINTR, also under SA_RESTART once a socket has a timeout (signal(7)):
  // every call here goes on after one. An interrupted connect carries on in
  // the kernel; repeating it says EALREADY until it is done, then EISCONN.
  while (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    if (errno == EISCONN) {
      break;
    }
    if (errno != EINTR && errno != EALREADY) {
      std::fprintf(stderr, "connect to the daemon: %s\n", std::strerror(errno));
      std::abort();  // the daemon stopped accepting
    }
  }
  timeval five{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &five, sizeof five);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &five, sizeof five);
  size_t sent = 0;
  while (sent < size) {
    ssize_t n = ::send(fd, data + sent, size - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      break;  // the server may close early (401, 413): what it answered is read below
    }
    sent += static_cast<size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  char buf[65536];
  while (true) {
    ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n == 0 || (n < 0 && errno == ECONNRESET)) {
      break;
    }
    if (n < 0 && errno == EINTR && std::chrono::steady_clock::now() < deadline) {
      continue;
    }
    if (n < 0) {
      std::fprintf(stderr, "reading the answer: %s\n", std::strerror(errno));
      std::abort();  // no answer and no close within 5 s: a hung request
    }
  }
  ::close(fd);
}

}  // namespace kickoff::fuzz

#endif  // KICKOFF_TESTS_FUZZ_FUZZ_DAEMON_H_
