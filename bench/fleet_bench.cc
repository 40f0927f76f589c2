// The simulated fleet (issue 24): thousands of worker slots in this process,
// asynchronous Beast clients on one thread, against a real kickoffd (the
// built binary, a process of its own) on loopback. No match is played: a
// slot leases a match, holds it for a think time drawn like a real match's
// (52-68 s about a mean, scaled so that the fleet asks for 250 completions/s),
// uploads an artifact and completes. Each worker of 16 slots renews its leases
// in one heartbeat a period (POST /v1/heartbeat), or with one request per task
// as workers did before it; the period is a match's 10 s in 65 s, scaled the
// same way, and the lease four periods.
//
// Per configuration it prints completions/s (and what the fleet asked),
// leases/s, heartbeat requests/s and leases renewed/s, p50/p99/max latency per
// route, kickoffd's CPU (% of one core) and peak RSS, the fleet's own CPU, the
// WAL's peak size, the requests in flight at the end, and errors. The window
// measured is FLEET_SECONDS long (default 60), after a warm-up of about one
// think time in which the slots start, spread evenly. FLEET_ONLY=NAME runs one
// configuration.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "client/api_client.h"
#include "client/routes.h"
#include "core/messages.h"
#include "core/sha256.h"
#include "core/strict_json.h"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace fs = std::filesystem;
using asio::awaitable;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using nlohmann::json;
using namespace std::chrono_literals;

struct Config {
  std::string name;
  int slots = 1000;
  int slots_per_worker = 16;
  bool batched = true;           // one heartbeat per worker, else one per task
  size_t artifact_bytes = 4096;  // uploaded before each completion
  double asked_per_s = 250;      // completions the fleet asks for
  double window_s = 60;
};

void Print(const std::string& name, double value, const char* unit) {
  std::printf(value >= 100 ? "%s: %.0f %s\n" : "%s: %.2f %s\n", name.c_str(), value, unit);
  std::fflush(stdout);
}

void RaiseOpenFileLimit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) == 0 && r.rlim_cur < r.rlim_max) {
    r.rlim_cur = r.rlim_max;
    (void)setrlimit(RLIMIT_NOFILE, &r);
  }
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// kickoffd from the build tree, on a data directory of its own that is
// removed at the end.
class Kickoffd {
 public:
  Kickoffd(const fs::path& dir, int lease_seconds) : dir_(dir) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string data = (dir_ / "data").string(), log = (dir_ / "kickoffd.log").string();
    const std::string lease = std::to_string(lease_seconds);
    std::vector<std::string> args = {
        KICKOFF_KICKOFFD,      "--data", data, "--listen", "127.0.0.1:0", "--lease-seconds", lease,
        "--max-batch-matches", "100000"};
    std::vector<char*> argv;
    for (std::string& a : args) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&files, 1, 2);
    if (posix_spawn(&pid_, KICKOFF_KICKOFFD, &files, nullptr, argv.data(), environ) != 0) {
      pid_ = -1;
    }
    posix_spawn_file_actions_destroy(&files);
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

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) {
    return 0;
  }
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

class Fleet {
 public:
  Fleet(const Config& config, const Kickoffd& daemon)
      : c_(config),
        d_(daemon),
        endpoint_(asio::ip::make_address("127.0.0.1"), daemon.port()),
        auth_("Bearer " + daemon.token()),
        think_s_(config.slots / config.asked_per_s),
        period_s_(think_s_ * 10.0 / 65.0),
        artifact_(config.artifact_bytes, 'k'),
        sha256_(kickoff::Sha256Hex(artifact_)) {}

  static int LeaseSeconds(const Config& c) {
    return std::max(2, static_cast<int>(std::ceil(4 * (c.slots / c.asked_per_s) * 10.0 / 65.0)));
  }
  // Matches enough for the whole run, with a margin.
  static int64_t MatchesNeeded(const Config& c) {
    const double think = c.slots / c.asked_per_s;
    return static_cast<int64_t>(c.asked_per_s * (1.2 * think + c.window_s) * 1.3) + c.slots;
  }

  void Run() {
    const auto start = Clock::now();
    const auto warm = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.15 * think_s_ + 2));
    t0_ = start + warm;
    warm_s_ = std::chrono::duration<double>(warm).count();
    t1_ = t0_ +
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c_.window_s));
    workers_.resize(
        static_cast<size_t>((c_.slots + c_.slots_per_worker - 1) / c_.slots_per_worker));
    std::uniform_real_distribution<double> offset(0, think_s_), phase(0, period_s_);
    for (size_t w = 0; w < workers_.size(); ++w) {
      workers_[w].name = "sim-" + std::to_string(w);
      asio::co_spawn(io_, Beats(workers_[w], start + Seconds(phase(rng_))), asio::detached);
    }
    for (int s = 0; s < c_.slots; ++s) {
      Worker& w = workers_[static_cast<size_t>(s / c_.slots_per_worker)];
      asio::co_spawn(io_, Slot(w, start + Seconds(offset(rng_))), asio::detached);
    }
    asio::co_spawn(io_, Watch(), asio::detached);
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    io_.run();
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    fleet_cpu_s_ = CpuOf(after) - CpuOf(before);
  }

  void Report() const {
    const std::string n = "fleet." + c_.name;
    const double w = c_.window_s;
    Print(n, static_cast<double>(c_.slots), "slots");
    Print(n, c_.asked_per_s, "completions/s asked");
    Print(n, static_cast<double>(completions_) / w, "completions/s");
    Print(n, static_cast<double>(leases_) / w, "leases/s");
    Print(n, static_cast<double>(beats_) / w, "heartbeat requests/s");
    Print(n, static_cast<double>(renewed_) / w, "leases renewed/s");
    if (c_.artifact_bytes > 0) {
      Print(n, static_cast<double>(uploaded_) / w / 1e6, "MB/s uploaded");
    }
    for (const auto& [route, ms] : latency_) {
      Print(n, Percentile(ms, 0.5), ("ms p50 " + route).c_str());
      Print(n, Percentile(ms, 0.99), ("ms p99 " + route).c_str());
      Print(n, ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end()),
            ("ms max " + route).c_str());
    }
    Print(n, 100.0 * kickoffd_cpu_s_ / w, "% CPU kickoffd");
    Print(n, 100.0 * fleet_cpu_s_ / (w + warm_s_), "% CPU fleet (warm-up included)");
    Print(n, d_.PeakRssMb(), "MB peak RSS kickoffd");
    Print(n, static_cast<double>(wal_peak_) / 1e6, "MB WAL peak");
    Print(n, static_cast<double>(in_flight_end_), "requests in flight at the end");
    Print(n, static_cast<double>(max_in_flight_), "requests in flight at most");
    int64_t errors = 0;
    for (const auto& [what, count] : errors_) {
      errors += count;
      std::printf("%s: error %s: %lld times\n", n.c_str(), what.c_str(),
                  static_cast<long long>(count));
    }
    Print(n, static_cast<double>(errors), "errors");
  }

 private:
  struct Worker {
    std::string name;
    std::map<int64_t, std::string> leases;  // task -> attempt
  };

  static Clock::duration Seconds(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  static double CpuOf(const rusage& r) {
    return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) +
           static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec) / 1e6;
  }
  bool InWindow(Clock::time_point t) const { return t >= t0_ && t < t1_; }

  awaitable<void> SleepUntil(Clock::time_point t) {
    asio::steady_timer timer(io_, t);
    co_await timer.async_wait(asio::as_tuple(asio::use_awaitable));
  }

  // A call, its latency kept when it started in the window, and its error
  // counted when it did not succeed.
  awaitable<Reply> Timed(const std::string& route, Connection& conn, http::verb verb,
                         const std::string& target, const std::string& body) {
    const auto start = Clock::now();
    ++in_flight_;
    Reply r = co_await conn.Call(verb, target, body);
    --in_flight_;
    if (InWindow(start)) {
      latency_[route].push_back(
          std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
    if (r.status < 200 || r.status > 299) {
      // By route, status and kickoffd's error code, not its detail (which
      // names the task).
      kickoff::Result<json> j = kickoff::ParseStrictJson(r.body, "error");
      const std::string code =
          j.ok() && j->is_object() && j->contains("error") && (*j)["error"].is_string()
              ? (*j)["error"].get<std::string>()
              : r.body.substr(0, 80);
      ++errors_[route + " " + (r.status == 0 ? "" : std::to_string(r.status) + " ") + code];
    }
    co_return r;
  }

  awaitable<void> Slot(Worker& w, Clock::time_point start) {
    Connection conn(io_, endpoint_, auth_);
    std::uniform_real_distribution<double> think(0.88 * think_s_, 1.12 * think_s_);
    const std::string ask =
        kickoff::msg::LeaseRequest{w.name, {kickoff::TaskKind::kMatch}, 1}.ToJson().dump();
    co_await SleepUntil(start);
    while (Clock::now() < t1_) {
      const Reply r = co_await Timed("lease", conn, http::verb::post, "/v1/lease", ask);
      kickoff::Result<json> j = kickoff::ParseStrictJson(r.body, "lease reply");
      kickoff::Result<kickoff::msg::LeaseReply> lease =
          r.status == 200 && j.ok()
              ? kickoff::msg::LeaseReply::FromJson(*j, "lease reply")
              : kickoff::Result<kickoff::msg::LeaseReply>(kickoff::Status::Unavailable("no lease"));
      if (!lease.ok() || lease->tasks.empty()) {
        co_await SleepUntil(Clock::now() + 1s);
        continue;
      }
      const kickoff::msg::LeasedTask task = lease->tasks.front();
      if (InWindow(Clock::now())) {
        ++leases_;
      }
      w.leases[task.id] = task.attempt_id;
      const auto done_at = Clock::now() + Seconds(think(rng_));
      if (done_at >= t1_) {
        co_await SleepUntil(t1_);  // still leased when the run ends
        break;
      }
      co_await SleepUntil(done_at);
      co_await Finish(conn, w, task);
    }
  }

  awaitable<void> Finish(Connection& conn, Worker& w, const kickoff::msg::LeasedTask& task) {
    const std::string base = "/v1/tasks/" + std::to_string(task.id);
    kickoff::msg::Completion done{task.attempt_id, true, "", {}, std::nullopt};
    done.result = json{{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}};
    if (!artifact_.empty()) {
      kickoff::client::routes::ArtifactPut put(task.id, "game.rcg.gz", task.attempt_id,
                                               static_cast<int64_t>(artifact_.size()), sha256_);
      const auto start = Clock::now();
      const Reply up = co_await Timed("upload", conn, http::verb::put,
                                      kickoff::client::routes::ArtifactUpload(put), artifact_);
      if (up.status == 200 || up.status == 201) {
        done.artifacts.push_back("game.rcg.gz");
        if (InWindow(start)) {
          uploaded_ += static_cast<int64_t>(artifact_.size());
        }
      }
    }
    const Reply c = co_await Timed("complete", conn, http::verb::post, base + "/complete",
                                   done.ToJson().dump());
    w.leases.erase(task.id);
    if (c.status == 200 && InWindow(Clock::now())) {
      ++completions_;
    }
  }

  awaitable<void> Beats(Worker& w, Clock::time_point first) {
    Connection conn(io_, endpoint_, auth_);
    auto next = first;
    while (next < t1_) {
      co_await SleepUntil(next);
      next += Seconds(period_s_);
      if (w.leases.empty()) {
        continue;
      }
      if (c_.batched) {
        co_await BeatAll(conn, w);
        continue;
      }
      const std::map<int64_t, std::string> leases = w.leases;
      for (const auto& [task, attempt] : leases) {
        const auto start = Clock::now();
        const Reply r = co_await Timed("heartbeat", conn, http::verb::post,
                                       "/v1/tasks/" + std::to_string(task) + "/heartbeat",
                                       kickoff::msg::AttemptRef{attempt}.ToJson().dump());
        if (r.status == 200 && InWindow(start)) {
          ++beats_;
          ++renewed_;
        }
      }
    }
  }

  awaitable<void> BeatAll(Connection& conn, Worker& w) {
    kickoff::msg::WorkerHeartbeat beat{w.name, {}};
    for (const auto& [task, attempt] : w.leases) {
      beat.leases.push_back({task, attempt});
    }
    const auto start = Clock::now();
    const Reply r =
        co_await Timed("heartbeat", conn, http::verb::post, "/v1/heartbeat", beat.ToJson().dump());
    kickoff::Result<json> j = kickoff::ParseStrictJson(r.body, "heartbeat reply");
    if (r.status != 200 || !j.ok()) {
      co_return;
    }
    kickoff::Result<kickoff::msg::WorkerHeartbeatReply> reply =
        kickoff::msg::WorkerHeartbeatReply::FromJson(*j, "heartbeat reply");
    if (!reply.ok()) {
      ++errors_["heartbeat reply: " + reply.status().message()];
      co_return;
    }
    for (const kickoff::msg::LeaseRefusal& no : reply->refused) {
      // A lease completed while the beat was on its way is refused as stale.
      if (w.leases.count(no.task) != 0) {
        ++errors_["heartbeat refused " + no.error];
      }
    }
    if (InWindow(start)) {
      ++beats_;
      renewed_ += static_cast<int64_t>(reply->renewed.size());
    }
  }

  // The WAL's size every 200 ms, kickoffd's CPU over the window, the
  // requests in flight.
  awaitable<void> Watch() {
    co_await SleepUntil(t0_);
    const double cpu0 = d_.CpuSeconds();
    while (Clock::now() < t1_) {
      std::error_code ec;
      const uintmax_t wal = fs::file_size(d_.wal(), ec);
      if (!ec) {
        wal_peak_ = std::max<int64_t>(wal_peak_, static_cast<int64_t>(wal));
      }
      max_in_flight_ = std::max(max_in_flight_, in_flight_);
      co_await SleepUntil(Clock::now() + 200ms);
    }
    kickoffd_cpu_s_ = d_.CpuSeconds() - cpu0;
    in_flight_end_ = in_flight_;
  }

  Config c_;
  const Kickoffd& d_;
  asio::io_context io_{1};
  tcp::endpoint endpoint_;
  std::string auth_;
  double think_s_, period_s_, warm_s_ = 0;
  std::string artifact_, sha256_;
  std::mt19937_64 rng_{24};
  Clock::time_point t0_, t1_;
  std::vector<Worker> workers_;
  std::map<std::string, std::vector<double>> latency_;
  std::map<std::string, int64_t> errors_;
  int64_t completions_ = 0, leases_ = 0, beats_ = 0, renewed_ = 0, uploaded_ = 0;
  int64_t in_flight_ = 0, max_in_flight_ = 0, in_flight_end_ = 0, wal_peak_ = 0;
  double kickoffd_cpu_s_ = 0, fleet_cpu_s_ = 0;
};

// Queues the matches a run needs, in batches of at most 50,000.
bool Submit(const Kickoffd& d, int64_t matches) {
  kickoff::client::Endpoint e;
  e.port = d.port();
  e.token = d.token();
  kickoff::client::ApiClient api(e);
  const auto file = [](const std::string& rel) {
    return *kickoff::ReadStrictJsonFile(std::string(KICKOFF_SOURCE_DIR) + "/" + rel);
  };
  json spec = file("configs/matchups/demo.json");
  json m = spec["matchups"][0];
  spec.erase("report");
  for (int64_t queued = 0; queued < matches;) {
    const int64_t rounds = std::min<int64_t>(25'000, (matches - queued + 1) / 2);
    m["rounds"] = rounds;
    spec["matchups"] = json::array({m});
    auto r = api.Call("POST", kickoff::client::routes::Batches(),
                      json{{"spec", spec},
                           {"teams", file("configs/teams/minisim.json")},
                           {"server", file("configs/servers/minisim.json")}});
    if (!r.ok()) {
      std::fprintf(stderr, "fleet_bench: submission: %s\n", r.status().ToString().c_str());
      return false;
    }
    queued += 2 * rounds;
  }
  return true;
}

void RunOne(const Config& c) {
  const fs::path dir =
      fs::temp_directory_path() / ("kickoff-fleet-" + c.name + "-" + std::to_string(::getpid()));
  Kickoffd d(dir, Fleet::LeaseSeconds(c));
  if (!d.ok()) {
    std::printf("fleet.%s: error kickoffd did not start (%s)\n", c.name.c_str(), KICKOFF_KICKOFFD);
    return;
  }
  if (!Submit(d, Fleet::MatchesNeeded(c))) {
    std::printf("fleet.%s: error the batches could not be submitted\n", c.name.c_str());
    return;
  }
  Fleet fleet(c, d);
  fleet.Run();
  fleet.Report();
}

}  // namespace

int main() {
  RaiseOpenFileLimit();
  const char* seconds = std::getenv("FLEET_SECONDS");
  const double window = seconds != nullptr ? std::atof(seconds) : 60.0;
  const char* only = std::getenv("FLEET_ONLY");
  std::vector<Config> configs;
  for (int slots : {1000, 4000, 16000}) {
    Config c;
    c.name = "slots_" + std::to_string(slots);
    c.slots = slots;
    configs.push_back(c);
  }
  Config per_task = configs.back();
  per_task.name = "slots_16000_heartbeat_per_task";
  per_task.batched = false;
  configs.push_back(per_task);
  // Uploads through kickoffd at a real match's size (6.8 MB rcg + 1.9 MB rcl,
  // gzip, as one file): 256 slots asking 250 completions/s, which no single
  // coordinator carries; what it takes is the figure.
  Config uploads;
  uploads.name = "uploads_8700kb";
  uploads.slots = 256;
  uploads.artifact_bytes = 8'700'000;
  uploads.window_s = std::min(window, 20.0);
  configs.push_back(uploads);
  for (Config& c : configs) {
    if (c.name != "uploads_8700kb") {
      c.window_s = window;
    }
    if (only == nullptr || c.name == only) {
      RunOne(c);
    }
  }
  return 0;
}
