// kickoffd's answers while its shared artifact root holds what once stalled
// it (issue 37): a FIFO in place of a recorded log, a large file on the
// verifier's thread (2 GiB, sparse: hashing it is CPU, not disk; no FUSE or
// loop mount is assumed here) and a verifier backlog (200 logs of 4 MiB).
// A real kickoffd from the build tree; the calls are a client's, one at a
// time on loopback.
//
//   shared_root.health_idle           /v1/health p50 and p99, nothing queued
//   shared_root.health_hostile        the same while the verifier works through the
//                                     backlog, with a GET of the FIFO's artifact
//                                     between every ten
//   shared_root.fifo_download         the slowest answer to that GET (409, at once)
//   shared_root.verifier_backlog      artifacts queued when the measuring began, and
//                                     the seconds the verifier took for them
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <numeric>

#include "bench/fleet_support.h"
#include "client/api_client.h"
#include "core/sha256.h"
#include "core/strict_json.h"

namespace kickoff::bench {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr int64_t kLarge = int64_t{2} << 30;
constexpr int64_t kLog = int64_t{4} << 20;
constexpr int kLogs = 200;

void Print(const std::string& name, double value, const char* unit) {
  std::printf(value >= 100 ? "%s: %.0f %s\n" : "%s: %.2f %s\n", name.c_str(), value, unit);
}

// The SHA-256 of n zero bytes (what a sparse file of n bytes holds).
std::string ZerosSha(int64_t n) {
  Sha256 h;
  const std::string chunk(1 << 20, '\0');
  for (int64_t left = n; left > 0; left -= static_cast<int64_t>(chunk.size())) {
    h.Update(std::string_view(chunk.data(), std::min<size_t>(chunk.size(), left)));
  }
  return h.HexDigest();
}

json Body(int rounds) {
  const std::string src = KICKOFF_SOURCE_DIR;
  json spec = *ReadStrictJsonFile(src + "/configs/matchups/demo.json");
  for (json& m : spec["matchups"]) {
    m["rounds"] = rounds;
  }
  spec.erase("extract");
  spec.erase("train");
  return {{"spec", spec},
          {"teams", *ReadStrictJsonFile(src + "/configs/teams/minisim.json")},
          {"server", *ReadStrictJsonFile(src + "/configs/servers/minisim.json")}};
}

class Run {
 public:
  explicit Run(const fs::path& dir)
      : root_(dir / "root"), kickoffd_(dir, 600, {"--artifact-root", (dir / "root").string()}) {
    client::Endpoint e;
    e.port = kickoffd_.port();
    e.token = kickoffd_.token();
    e.timeout = std::chrono::seconds(30);
    api_ = std::make_unique<client::ApiClient>(e);
  }
  bool ok() { return kickoffd_.ok() && api_->Call("POST", "/v1/batches", Body(60)).ok(); }

  // Leases a match, puts a sparse file of `size` bytes where its log goes
  // and completes it; the task's id.
  std::string Complete(int64_t size, const std::string& sha) {
    auto lease =
        api_->Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
    if (!lease.ok() || (*lease)["tasks"].empty()) {
      return "";
    }
    const json t = (*lease)["tasks"][0];
    const std::string id = std::to_string(t["id"].get<int64_t>());
    const std::string rel = "b1/t" + id + "/" + t["attempt_id"].get<std::string>() + "/game.rcg.gz";
    fs::create_directories((root_ / rel).parent_path());
    const int fd = ::open((root_ / rel).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::ftruncate(fd, size) != 0) {
      return "";
    }
    ::close(fd);
    last_ = root_ / rel;
    const json a = {{"name", "game.rcg.gz"}, {"path", rel}, {"size", size}, {"sha256", sha}};
    auto r = api_->Call(
        "POST", "/v1/tasks/" + id + "/complete",
        json{{"attempt_id", t["attempt_id"]}, {"success", true}, {"shared_artifacts", {a}}});
    return r.ok() ? id : "";
  }
  const fs::path& last() const { return last_; }

  // Milliseconds of one call.
  double Timed(const std::string& target, bool token, int* status) {
    const auto t0 = Clock::now();
    auto r = api_->Raw("GET", target, "", token);
    *status = r.ok() ? r->status : 0;
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  int64_t Queued() {
    auto r = api_->Raw("GET", "/metrics");
    if (!r.ok()) {
      return -1;
    }
    const std::string key = "\nkickoff_shared_verify_queue ";
    const size_t at = r->body.find(key);
    return at == std::string::npos ? -1 : std::atoll(r->body.c_str() + at + key.size());
  }

 private:
  fs::path root_;
  Kickoffd kickoffd_;
  std::unique_ptr<client::ApiClient> api_;
  fs::path last_;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) {
    return 0;
  }
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

void Health(const std::string& name, const std::vector<double>& ms) {
  Print(name + "_p50", Percentile(ms, 0.5), "ms");
  Print(name + "_p99", Percentile(ms, 0.99), "ms");
}

}  // namespace
}  // namespace kickoff::bench

int main() {
  using namespace kickoff::bench;
  const fs::path dir =
      fs::temp_directory_path() / ("shared_root_bench." + std::to_string(getpid()));
  Run run(dir);
  if (!run.ok()) {
    std::printf("shared_root: error kickoffd did not start or take the batch\n");
    return 1;
  }
  int status = 0;
  std::vector<double> idle;
  for (int i = 0; i < 1000; ++i) {
    idle.push_back(run.Timed("/v1/health", false, &status));
  }
  Health("shared_root.health_idle", idle);
  // The large file first, so that the FIFO and the backlog wait behind it.
  const std::string log_sha = ZerosSha(kLog);
  bool ok = !run.Complete(kLarge, ZerosSha(kLarge)).empty();
  const std::string fifo = run.Complete(kLog, log_sha);
  ok = ok && !fifo.empty() && fs::remove(run.last()) && ::mkfifo(run.last().c_str(), 0600) == 0;
  for (int i = 0; ok && i < kLogs; ++i) {
    ok = !run.Complete(kLog, log_sha).empty();
  }
  if (!ok) {
    std::printf("shared_root: error the completions were not taken\n");
    return 1;
  }
  const int64_t queued = run.Queued();
  const auto t0 = Clock::now();
  std::vector<double> hostile, fifo_ms;
  while (run.Queued() != 0 || hostile.size() < 1000) {
    if (Clock::now() - t0 > std::chrono::minutes(5)) {
      std::printf("shared_root: error the verifier's queue did not drain in 5 minutes\n");
      return 1;
    }
    for (int i = 0; i < 10; ++i) {
      hostile.push_back(run.Timed("/v1/health", false, &status));
    }
    fifo_ms.push_back(run.Timed("/v1/tasks/" + fifo + "/artifacts/game.rcg.gz", true, &status));
    if (status != 409) {
      std::printf("shared_root: error the FIFO's artifact was answered %d\n", status);
      return 1;
    }
  }
  const double drained = std::chrono::duration<double>(Clock::now() - t0).count();
  Health("shared_root.health_hostile", hostile);
  Print("shared_root.fifo_download_max", *std::max_element(fifo_ms.begin(), fifo_ms.end()), "ms");
  Print("shared_root.verifier_backlog", static_cast<double>(queued), "artifacts");
  Print("shared_root.verifier_backlog_drained", drained, "s");
  return 0;
}
