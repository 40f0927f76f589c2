#include "tests/support/tcp_proxy.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <list>
#include <vector>

namespace kickoff::testing {

int ConnectLoopback(int port) {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

namespace {

bool WriteAll(int fd, const char* p, size_t n) {
  while (n > 0) {
    ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w <= 0) {
      return false;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

}  // namespace

struct TcpProxy::Pair {
  int client = -1, server = -1;
  std::string head;      // the first bytes from the client, up to its first line
  size_t forwarded = 0;  // client -> server bytes
  bool decided = false;  // whether the first line has been seen
  bool to_hold = false;  // held once `limit` bytes have gone
  size_t limit = 0;
  bool held = false;
  bool closed = false;
};

TcpProxy::TcpProxy(int target_port) : target_port_(target_port) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::listen(listen_fd_, 64);
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  (void)!::pipe2(wake_, O_CLOEXEC);
  thread_ = std::thread([this] { Loop(); });
}

TcpProxy::~TcpProxy() {
  stop_ = true;
  (void)!::write(wake_[1], "x", 1);
  thread_.join();
  for (int fd : {listen_fd_, wake_[0], wake_[1]}) {
    ::close(fd);
  }
}

void TcpProxy::HoldAfter(const std::string& needle, size_t after_bytes, int times) {
  std::lock_guard<std::mutex> lock(mu_);
  needle_ = needle;
  after_bytes_ = after_bytes;
  times_ = times;
}

void TcpProxy::Accept(std::list<Pair>& pairs) {
  const int c = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
  const int s = c >= 0 ? ConnectLoopback(target_port_) : -1;
  if (s >= 0) {
    Pair p;
    p.client = c;
    p.server = s;
    pairs.push_back(std::move(p));
  } else if (c >= 0) {
    ::close(c);
  }
}

bool TcpProxy::HoldsLine(const std::string& first_line, size_t* after) {
  std::lock_guard<std::mutex> lock(mu_);
  if (needle_.empty() || first_line.find(needle_) == std::string::npos || times_ == 0) {
    return false;
  }
  *after = after_bytes_;
  times_ = times_ > 0 ? times_ - 1 : times_;
  return true;
}

void TcpProxy::Forward(Pair& p, bool from_client, std::vector<char>& buf) {
  if (from_client && p.held) {
    // Held: what the client sends is dropped (read, so that its close is
    // not stuck behind a full window); when it goes away, the server sees
    // the request end halfway.
    if (::recv(p.client, buf.data(), buf.size(), MSG_DONTWAIT) <= 0) {
      p.closed = true;
    }
    return;
  }
  const int from = from_client ? p.client : p.server;
  const int to = from_client ? p.server : p.client;
  size_t want = buf.size();
  if (from_client && p.to_hold) {
    want = std::min(want, p.limit - p.forwarded);
  }
  const ssize_t n = ::recv(from, buf.data(), want, MSG_DONTWAIT);
  if (n <= 0) {
    p.closed = true;
    return;
  }
  if (from_client && !p.decided) {
    p.head.append(buf.data(), static_cast<size_t>(n));
    if (p.head.find('\n') != std::string::npos || p.head.size() > 4096) {
      p.decided = true;
      p.to_hold = HoldsLine(p.head.substr(0, p.head.find('\n')), &p.limit);
    }
  }
  size_t n_out = static_cast<size_t>(n);
  if (from_client && p.to_hold && p.forwarded + n_out > p.limit) {
    n_out = p.limit - p.forwarded;  // the rest of this read is never sent
  }
  if (!WriteAll(to, buf.data(), n_out)) {
    p.closed = true;
    return;
  }
  if (from_client) {
    p.forwarded += n_out;
    if (p.to_hold && p.forwarded >= p.limit) {
      p.held = true;
      ++held_;
    }
  }
}

void TcpProxy::Loop() {
  std::list<Pair> pairs;
  std::vector<char> buf(1 << 16);
  while (!stop_) {
    if (paused_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    std::vector<pollfd> fds = {{wake_[0], POLLIN, 0}, {listen_fd_, POLLIN, 0}};
    std::vector<std::pair<Pair*, bool>> who;  // (pair, from the client)
    for (Pair& p : pairs) {
      fds.push_back({p.client, POLLIN, 0});
      who.emplace_back(&p, true);
      fds.push_back({p.server, POLLIN, 0});
      who.emplace_back(&p, false);
    }
    if (::poll(fds.data(), fds.size(), 200) <= 0) {
      continue;
    }
    if (fds[1].revents & POLLIN) {
      Accept(pairs);
    }
    for (size_t i = 2; i < fds.size(); ++i) {
      if (fds[i].revents != 0 && !who[i - 2].first->closed) {
        Forward(*who[i - 2].first, who[i - 2].second, buf);
      }
    }
    for (auto it = pairs.begin(); it != pairs.end();) {
      if (it->closed) {
        ::close(it->client);
        ::close(it->server);
        it = pairs.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (Pair& p : pairs) {
    ::close(p.client);
    ::close(p.server);
  }
}

}  // namespace kickoff::testing
