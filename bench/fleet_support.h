// The parts of bench/fleet_bench.cc that are not the fleet: kickoffd from the
// build tree as a process of its own (its CPU time and peak RSS read from
// /proc), and one keep-alive HTTP connection for Beast coroutines.
#ifndef KICKOFF_BENCH_FLEET_SUPPORT_H_
#define KICKOFF_BENCH_FLEET_SUPPORT_H_

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace kickoff::bench {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace fs = std::filesystem;
using asio::awaitable;
using tcp = asio::ip::tcp;
using namespace std::chrono_literals;

inline void RaiseOpenFileLimit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) == 0 && r.rlim_cur < r.rlim_max) {
    r.rlim_cur = r.rlim_max;
    (void)setrlimit(RLIMIT_NOFILE, &r);
  }
}

inline std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// kickoffd from the build tree, on a data directory of its own that is
// removed at the end.
class Kickoffd {
 public:
  Kickoffd(const fs::path& dir, int lease_seconds, const std::vector<std::string>& extra = {})
      : dir_(dir) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string data = (dir_ / "data").string(), log = (dir_ / "kickoffd.log").string();
    const std::string lease = std::to_string(lease_seconds);
    std::vector<std::string> args = {
        KICKOFF_KICKOFFD,      "--data", data, "--listen", "127.0.0.1:0", "--lease-seconds", lease,
        "--max-batch-matches", "100000"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (std::string& a : args) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    // fork and exec (this process has one thread yet), so that kickoffd gets
    // SIGTERM when the benchmark dies: a crashed run left one behind.
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) {
        _exit(127);  // the benchmark is gone already
      }
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
      }
      execv(KICKOFF_KICKOFFD, argv.data());
      _exit(127);
    }
    const fs::path addr = dir_ / "data" / "kickoffd.addr";
    for (int i = 0; i < 200 && pid_ > 0 && !fs::exists(addr); ++i) {
      std::this_thread::sleep_for(50ms);
    }
    const std::string text = ReadAll(addr);
    if (const auto colon = text.rfind(':'); colon != std::string::npos) {
      port_ = static_cast<uint16_t>(std::atoi(text.c_str() + colon + 1));
    }
    token_ = ReadAll(dir_ / "data" / "token");
    while (!token_.empty() && (token_.back() == '\n' || token_.back() == '\r')) {
      token_.pop_back();
    }
  }
  ~Kickoffd() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Kickoffd(const Kickoffd&) = delete;
  Kickoffd& operator=(const Kickoffd&) = delete;

  bool ok() const { return pid_ > 0 && port_ != 0 && !token_.empty(); }
  uint16_t port() const { return port_; }
  const fs::path& dir() const { return dir_; }
  const std::string& token() const { return token_; }
  fs::path wal() const { return dir_ / "data" / "kickoff.db-wal"; }

  // User and system CPU seconds so far (/proc/PID/stat).
  double CpuSeconds() const {
    const std::string stat = ReadAll("/proc/" + std::to_string(pid_) + "/stat");
    std::istringstream rest(stat.substr(stat.rfind(')') + 2));
    std::vector<std::string> f{std::istream_iterator<std::string>(rest), {}};
    if (f.size() < 13) {
      return 0;
    }
    return (std::stod(f[11]) + std::stod(f[12])) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }
  // Peak resident set (VmHWM) in MB.
  double PeakRssMb() const {
    std::istringstream in(ReadAll("/proc/" + std::to_string(pid_) + "/status"));
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("VmHWM:", 0) == 0) {
        return std::stod(line.substr(6)) / 1024.0;
      }
    }
    return 0;
  }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
  uint16_t port_ = 0;
  std::string token_;
};

struct Reply {
  int status = 0;  // 0: no answer (the connection failed)
  std::string body;
};

// One keep-alive HTTP connection, opened when first used and again after it
// drops.
class Connection {
 public:
  Connection(asio::io_context& io, tcp::endpoint endpoint, const std::string& auth)
      : stream_(io), endpoint_(endpoint), auth_(auth) {}

  awaitable<Reply> Call(http::verb verb, const std::string& target, const std::string& body) {
    beast::error_code ec;
    if (!open_) {
      co_await stream_.async_connect(endpoint_, asio::redirect_error(asio::use_awaitable, ec));
      if (ec) {
        Close();
        co_return Reply{0, "connect: " + ec.message()};
      }
      open_ = true;
    }
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, "127.0.0.1");
    req.set(http::field::authorization, auth_);
    if (!body.empty()) {
      req.set(http::field::content_type,
              verb == http::verb::put ? "application/octet-stream" : "application/json");
      req.body() = body;
    }
    req.keep_alive(true);
    req.prepare_payload();
    co_await http::async_write(stream_, req, asio::redirect_error(asio::use_awaitable, ec));
    http::response<http::string_body> res;
    if (!ec) {
      co_await http::async_read(stream_, buffer_, res,
                                asio::redirect_error(asio::use_awaitable, ec));
    }
    if (ec) {
      Close();
      co_return Reply{0, ec.message()};
    }
    if (!res.keep_alive()) {
      Close();
    }
    co_return Reply{static_cast<int>(res.result_int()), std::move(res.body())};
  }

 private:
  void Close() {
    beast::error_code ignored;
    stream_.socket().close(ignored);
    buffer_.clear();
    open_ = false;
  }

  beast::tcp_stream stream_;
  tcp::endpoint endpoint_;
  const std::string& auth_;
  beast::flat_buffer buffer_;
  bool open_ = false;
};

}  // namespace kickoff::bench

#endif  // KICKOFF_BENCH_FLEET_SUPPORT_H_
