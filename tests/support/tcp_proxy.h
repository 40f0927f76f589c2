// TcpProxy: a loopback TCP forwarder between a client and a server, for
// fault tests: it can hold a connection in the middle of a request (nothing
// more is forwarded from the client, the connection stays open), so that a
// test can kill the client while its upload is half sent, or see it give up
// on a connection that went silent and resume on a new one.
//
// One thread, poll(); tests only.
#ifndef KICKOFF_TESTS_SUPPORT_TCP_PROXY_H_
#define KICKOFF_TESTS_SUPPORT_TCP_PROXY_H_

#include <atomic>
#include <cstddef>
#include <list>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace kickoff::testing {

// A TCP connection to 127.0.0.1:port; -1 when refused.
int ConnectLoopback(int port);

class TcpProxy {
 public:
  explicit TcpProxy(int target_port);  // listens on 127.0.0.1, a free port
  ~TcpProxy();
  TcpProxy(const TcpProxy&) = delete;
  TcpProxy& operator=(const TcpProxy&) = delete;

  int port() const { return port_; }
  // From now on, a connection whose first line contains `needle` is held once
  // `after_bytes` of it have been forwarded; only the first `times` such
  // connections when times >= 0.
  void HoldAfter(const std::string& needle, size_t after_bytes, int times = -1);
  // Connections held so far.
  int held() const { return held_; }
  // While paused nothing moves either way and no connection is taken up, as
  // when the link is down; Resume() lets everything go on.
  void Pause() { paused_ = true; }
  void Resume() { paused_ = false; }

 private:
  struct Pair;  // a client's connection and the proxy's to the target
  void Loop();
  void Accept(std::list<Pair>& pairs);
  // Moves what one side of a pair has sent to the other (or drops it, once
  // the pair is held).
  void Forward(Pair& p, bool from_client, std::vector<char>& buf);
  // Whether a connection with this first line is held, and after how many bytes.
  bool HoldsLine(const std::string& first_line, size_t* after);

  int listen_fd_ = -1;
  int port_ = 0;
  int target_port_;
  int wake_[2] = {-1, -1};
  std::mutex mu_;
  std::string needle_;
  size_t after_bytes_ = 0;
  int times_ = -1;
  std::atomic<int> held_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> paused_{false};
  std::thread thread_;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_TCP_PROXY_H_
