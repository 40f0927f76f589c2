// The simulated fleet (issue 24): thousands of worker slots in this process,
// asynchronous Beast clients on one thread, against a real kickoffd (the
// built binary, a process of its own) on loopback. No match is played: a
// slot leases a match, holds it for a think time drawn like a real match's
// (52-68 s about a mean, scaled so that the fleet asks for 250 completions/s),
// uploads an artifact (or, with a shared artifact root, links it into the
// root and names it in the completion) and completes. Each worker of 16
// slots renews its leases in one heartbeat a period (POST /v1/heartbeat), or
// with one request per task as workers did before it; the period is a
// match's 10 s in 65 s, scaled the same way, and the lease four periods.
//
// Per configuration it prints completions/s (and what the fleet asked),
// leases/s, heartbeat requests/s and leases renewed/s, p50/p99/max latency per
// route, kickoffd's CPU (% of one core) and peak RSS, the fleet's own CPU, the
// WAL's peak size, the requests in flight at the end, and errors. The window
// measured is FLEET_SECONDS long (default 60), after a warm-up of about one
// think time in which the slots start, spread evenly. FLEET_ONLY=NAME runs one
// configuration.
#include <sys/resource.h>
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
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench/fleet_support.h"
#include "client/api_client.h"
#include "client/routes.h"
#include "core/artifact_root.h"
#include "core/messages.h"
#include "core/sha256.h"
#include "core/strict_json.h"

namespace {

// Kickoffd, Connection, Reply, RaiseOpenFileLimit and the namespace aliases
// (asio, beast, http, fs, awaitable, tcp).
using namespace kickoff::bench;  // NOLINT: the fleet's own support
using Clock = std::chrono::steady_clock;
using nlohmann::json;
using namespace std::chrono_literals;

struct Config {
  std::string name;
  int slots = 1000;
  int slots_per_worker = 16;
  bool batched = true;           // one heartbeat per worker, else one per task
  size_t artifact_bytes = 4096;  // uploaded before each completion
  // Registered in a shared artifact root (kickoffd --artifact-root) instead
  // of uploaded: a hard link of one file of artifact_bytes at the attempt's
  // place, so that the fleet's thread and disk do not write 2 GB/s.
  bool shared = false;
  double asked_per_s = 250;  // completions the fleet asks for
  double window_s = 60;
  int lease_seconds = 0;  // 0: four heartbeat periods
};

void Print(const std::string& name, double value, const char* unit) {
  std::printf(value >= 100 ? "%s: %.0f %s\n" : "%s: %.2f %s\n", name.c_str(), value, unit);
  std::fflush(stdout);
}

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
        sha256_(kickoff::Sha256Hex(artifact_)) {
    if (c_.shared) {
      source_ = daemon.dir() / "shared" / "fleet-source";
      std::ofstream(source_, std::ios::binary) << artifact_;
    }
  }

  static int LeaseSeconds(const Config& c) {
    if (c.lease_seconds > 0) {
      return c.lease_seconds;
    }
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
      Print(n, static_cast<double>(uploaded_) / w / 1e6,
            c_.shared ? "MB/s registered in the shared root" : "MB/s uploaded");
    }
    for (const auto& [route, ms] : latency_) {
      Print(n, Percentile(ms, 0.5), ("ms p50 " + route).c_str());
      Print(n, Percentile(ms, 0.99), ("ms p99 " + route).c_str());
      const auto& [worst, at] = worst_.at(route);
      Print(n, worst, ("ms max " + route).c_str());
      Print(n, at, ("s into the window, the slowest " + route).c_str());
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
    for (const auto& [what, count] : expected_) {
      std::printf("%s: expected %s: %lld times\n", n.c_str(), what.c_str(),
                  static_cast<long long>(count));
    }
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
  // Every argument is a named object of the caller: GCC 12 has destroyed
  // temporaries of a co_await's full-expression twice.
  awaitable<Reply> Timed(const char* route, Connection& conn, http::verb verb,
                         const std::string& target, const std::string& body,
                         bool count_errors = true) {
    const auto start = Clock::now();
    ++in_flight_;
    Reply r = co_await conn.Call(verb, target, body);
    --in_flight_;
    if (InWindow(start)) {
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      latency_[route].push_back(ms);
      if (auto& [worst, at] = worst_[route]; ms > worst) {
        worst = ms;
        at = std::chrono::duration<double>(start - t0_).count();
      }
    }
    if (count_errors && (r.status < 200 || r.status > 299)) {
      // By route, status and kickoffd's error code, not its detail (which
      // names the task).
      kickoff::Result<json> j = kickoff::ParseStrictJson(r.body, "error");
      const std::string code =
          j.ok() && j->is_object() && j->contains("error") && (*j)["error"].is_string()
              ? (*j)["error"].get<std::string>()
              : r.body.substr(0, 80);
      ++errors_[std::string(route) + " " + (r.status == 0 ? "" : std::to_string(r.status) + " ") +
                code];
    }
    co_return r;
  }

  awaitable<void> Slot(Worker& w, Clock::time_point start) {
    Connection conn(io_, endpoint_, auth_);
    std::uniform_real_distribution<double> think(0.88 * think_s_, 1.12 * think_s_);
    const std::string ask =
        kickoff::msg::LeaseRequest{w.name, {kickoff::TaskKind::kMatch}, 1}.ToJson().dump();
    const std::string route = kickoff::client::routes::Lease();
    co_await SleepUntil(start);
    while (Clock::now() < t1_) {
      const Reply r = co_await Timed("lease", conn, http::verb::post, route, ask);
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
        // Still leased when the window ends: it ends after it, so that the
        // fleet's own wind-down (thousands of slots waking, their sockets
        // closing) is not timed.
        co_await SleepUntil(t1_ + 2s);
        break;
      }
      co_await SleepUntil(done_at);
      co_await Finish(conn, w, task);
    }
  }

  awaitable<void> Finish(Connection& conn, Worker& w, const kickoff::msg::LeasedTask& task) {
    const std::string base = "/v1/tasks/" + std::to_string(task.id);
    kickoff::msg::Completion done{task.attempt_id, true, "", {}, std::nullopt, {}};
    done.result = json{{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}};
    if (c_.shared) {
      Register(task, done);
    } else if (!artifact_.empty()) {
      kickoff::client::routes::ArtifactPut put(task.id, "game.rcg.gz", task.attempt_id,
                                               static_cast<int64_t>(artifact_.size()), sha256_);
      const auto start = Clock::now();
      const std::string target = kickoff::client::routes::ArtifactUpload(put);
      const Reply up = co_await Timed("upload", conn, http::verb::put, target, artifact_);
      if (up.status == 200 || up.status == 201) {
        done.artifacts.push_back("game.rcg.gz");
        if (InWindow(start)) {
          uploaded_ += static_cast<int64_t>(artifact_.size());
        }
      }
    }
    const std::string target = base + "/complete", body = done.ToJson().dump();
    const Reply c = co_await Timed("complete", conn, http::verb::post, target, body);
    w.leases.erase(task.id);
    if (c.status == 200 && InWindow(Clock::now())) {
      ++completions_;
    }
  }

  // What a worker with --artifact-root does before it completes, without
  // the copy: the log appears at the attempt's place in the root.
  void Register(const kickoff::msg::LeasedTask& task, kickoff::msg::Completion& done) {
    const std::string rel =
        kickoff::artifact_root::PathOf(task.batch, task.id, task.attempt_id, "game.rcg.gz");
    const fs::path at = d_.dir() / "shared" / rel;
    std::error_code ec;
    fs::create_directories(at.parent_path(), ec);
    fs::create_hard_link(source_, at, ec);
    if (ec) {
      ++errors_["registering " + rel + ": " + ec.message()];
      return;
    }
    done.shared_artifacts.push_back(
        {"game.rcg.gz", rel, static_cast<int64_t>(artifact_.size()), sha256_});
    if (InWindow(Clock::now())) {
      uploaded_ += static_cast<int64_t>(artifact_.size());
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
      const std::vector<std::pair<int64_t, std::string>> leases(w.leases.begin(), w.leases.end());
      for (size_t i = 0; i < leases.size(); ++i) {
        if (w.leases.count(leases[i].first) == 0) {
          continue;  // completed while the earlier beats went
        }
        const auto start = Clock::now();
        const std::string target =
            kickoff::client::routes::TaskAction(leases[i].first, "heartbeat");
        const std::string body = kickoff::msg::AttemptRef{leases[i].second}.ToJson().dump();
        const Reply r = co_await Timed("heartbeat", conn, http::verb::post, target, body, false);
        if (r.status == 409 && w.leases.count(leases[i].first) == 0) {
          ++expected_["heartbeat 409 conflict of a task completed while its beat went"];
        } else if (r.status != 200) {
          ++errors_["heartbeat " + std::to_string(r.status)];
        }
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
    const std::string target = kickoff::client::routes::Heartbeat(), body = beat.ToJson().dump();
    const Reply r = co_await Timed("heartbeat", conn, http::verb::post, target, body);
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
  fs::path source_;  // the file every registered log links to
  std::mt19937_64 rng_{24};
  Clock::time_point t0_, t1_;
  std::vector<Worker> workers_;
  std::map<std::string, std::vector<double>> latency_;
  std::map<std::string, int64_t> errors_, expected_;
  std::map<std::string, std::pair<double, double>> worst_;  // ms, and when (s into the window)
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

// How far kickoffd's verifier got with the registered logs, from /metrics.
void ReportVerifier(const Config& c, const Kickoffd& d) {
  kickoff::client::Endpoint e;
  e.port = d.port();
  e.token = d.token();
  kickoff::client::ApiClient api(e);
  auto metrics = api.Raw("GET", "/metrics");
  if (!metrics.ok()) {
    std::printf("fleet.%s: error /metrics: %s\n", c.name.c_str(),
                metrics.status().ToString().c_str());
    return;
  }
  std::istringstream lines(metrics->body);
  for (std::string line; std::getline(lines, line);) {
    for (const char* name :
         {"kickoff_shared_artifacts_recorded_total ",
          "kickoff_shared_artifacts_verified_total{result=\"digest\"} ",
          "kickoff_shared_artifacts_verified_total{result=\"mismatch\"} ",
          "kickoff_shared_verify_queue ", "kickoff_shared_verify_dropped_total "}) {
      if (line.rfind(name, 0) == 0) {
        std::printf("fleet.%s: %s (kickoffd, at the end)\n", c.name.c_str(), line.c_str());
      }
    }
  }
}

void RunOne(const Config& c) {
  const fs::path dir =
      fs::temp_directory_path() / ("kickoff-fleet-" + c.name + "-" + std::to_string(::getpid()));
  std::vector<std::string> extra;
  if (c.shared) {
    extra = {"--artifact-root", (dir / "shared").string()};
  }
  Kickoffd d(dir, Fleet::LeaseSeconds(c), extra);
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
  if (c.shared) {
    ReportVerifier(c, d);
  }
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
  // Where one kickoffd saturates: the same 16,000 slots asking twice and
  // four times as much (shorter think times).
  for (double rate : {500.0, 1000.0}) {
    Config c = configs.back();
    c.name = "slots_16000_asking_" + std::to_string(static_cast<int>(rate));
    c.asked_per_s = rate;
    configs.push_back(c);
  }
  Config per_task = configs[2];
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
  uploads.lease_seconds = 60;  // as a real deployment's: uploads queue far past a scaled period
  configs.push_back(uploads);
  // The same 16,000 slots registering their logs in a shared root: 4 KB
  // files, then a real match's size (kickoffd's verifier hashes each).
  Config shared = configs[2];
  shared.name = "slots_16000_shared_root";
  shared.shared = true;
  configs.push_back(shared);
  for (double rate : {500.0, 1000.0}) {  // where it saturates without uploads
    shared.name = "slots_16000_shared_root_asking_" + std::to_string(static_cast<int>(rate));
    shared.asked_per_s = rate;
    configs.push_back(shared);
  }
  shared.name = "slots_16000_shared_root_8700kb";
  shared.asked_per_s = 250;
  shared.artifact_bytes = 8'700'000;
  configs.push_back(shared);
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
