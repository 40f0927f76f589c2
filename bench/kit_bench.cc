// The librcsc kit's cost per call (integrations/librcsc/README.md, "Cost per
// call"): ReceiverPredictor::Predict, the features of one world and one
// forward pass of a high-level model of the trainer's default size
// (385-256-64-11), as a defender asks it about the opponents' holder. The
// worlds are the held play_on records of ../shared/data's rcssserver 19 log
// as the other side's agent sees them (random worlds when the log is absent).
// Each call is timed alone, in wall time and in the thread's CPU time (the
// wall time's p99 is mostly preemption on a busy machine); 20,000 calls
// after 1,000 to warm up.
//
//   kit.predict_high_us_median / _p99: wall (target p99 at most 1000 us)
//   kit.predict_high_cpu_us_median / _p99: CPU time of the same calls
//   kit.features_us_median / _p99: the features alone
//
// With KICKOFF_RCSS_PREFIX set, the same inside a librcsc program:
// tests/real/kit_probe.cc, compiled against the prefix's librcsc, feeds a
// real rcsc::WorldModel the log's first 2,500 play_on records as fullstate
// messages and times kickoff_librcsc::Predict (the WorldModel's snapshot,
// the features, the network) at each held cycle:
//   kit.agent_predict_high_us_median / _p99, and _cpu_us_ the same in CPU time
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "analysis/possession_detector.h"
#include "analysis/rcg_reader.h"
#include "core/train_defaults.h"
#include "integrations/librcsc/kickoff_features.h"
#include "integrations/librcsc/kickoff_receiver.h"
#include "tests/real/kit_probe_input.h"
#include "trainer/mlp.h"

namespace {

using kickoff_librcsc::Team;
using kickoff_librcsc::WorldSnapshot;

constexpr int kCalls = 20'000;
constexpr int kWarmUp = 1'000;

struct World {
  WorldSnapshot snapshot;
  Team passing = Team::kTheirs;
};

// The held play_on records of a log, each as the agent of the side that
// does not hold the ball sees it (the holder is theirs).
class HeldWorlds : public kickoff::analysis::RcgHandler {
 public:
  void OnServerParam(const std::map<std::string, std::string>& p) override {
    log_.OnServerParam(p);
  }
  void OnPlayerType(int id, const std::map<std::string, std::string>& p) override {
    log_.OnPlayerType(id, p);
  }
  void OnPlayMode(int, std::string_view mode) override { play_on_ = mode == "play_on"; }
  void OnShow(const kickoff::analysis::RcgShow& show) override {
    const std::optional<size_t> holder = play_on_ ? HolderOf(show, log_) : std::nullopt;
    if (!holder) {
      return;
    }
    const char agent = *holder < 11 ? 'r' : 'l';
    const double s = agent == 'r' ? -1.0 : 1.0;
    World w;
    w.snapshot.ball = {s * show.ball_x, s * show.ball_y, s * show.ball_vx, s * show.ball_vy};
    const size_t own = agent == 'r' ? 11 : 0;
    for (size_t i = 0; i < 11; ++i) {
      for (auto [from, to] : {std::pair{own + i, &w.snapshot.ours[i]},
                              std::pair{11 - own + i, &w.snapshot.theirs[i]}}) {
        const auto& p = show.players[from];
        *to = {p.present(), s * p.x, s * p.y, s * p.vx, s * p.vy, log_.KickableArea(p.type)};
      }
    }
    worlds.push_back(w);
  }

  std::vector<World> worlds;

 private:
  kickoff::analysis::LogContext log_;
  bool play_on_ = false;
};

std::vector<World> RandomWorlds(int n) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> x(-52.5, 52.5), y(-34, 34), v(-1, 1);
  std::vector<World> out(static_cast<size_t>(n));
  for (World& w : out) {
    w.snapshot.ball = {x(rng), y(rng), v(rng), v(rng)};
    for (auto* team : {&w.snapshot.ours, &w.snapshot.theirs}) {
      for (auto& p : *team) {
        p = {true, x(rng), y(rng), v(rng), v(rng)};
      }
    }
  }
  return out;
}

std::string SharedLog();

std::vector<World> Worlds(std::string* source) {
  const std::string log = SharedLog();
  HeldWorlds held;
  if (std::filesystem::exists(log) && kickoff::analysis::ReadRcg(log, held).ok() &&
      !held.worlds.empty()) {
    *source = std::to_string(held.worlds.size()) + " held records of a real log";
    return held.worlds;
  }
  *source = "random worlds (no ../shared/data)";
  return RandomWorlds(5000);
}

double Percentile(std::vector<double> v, double p) {
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

double ThreadCpuMicros() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) / 1e3;
}

struct Times {
  std::vector<double> wall_us, cpu_us;
};

// Wall and CPU microseconds of each of kCalls calls of f(world), after kWarmUp.
template <typename F>
Times Time(const std::vector<World>& worlds, F&& f) {
  Times t;
  t.wall_us.reserve(kCalls);
  t.cpu_us.reserve(kCalls);
  for (int i = 0; i < kWarmUp + kCalls; ++i) {
    const World& w = worlds[static_cast<size_t>(i) % worlds.size()];
    const double cpu = ThreadCpuMicros();
    const auto start = std::chrono::steady_clock::now();
    f(w);
    const auto end = std::chrono::steady_clock::now();
    const double cpu_end = ThreadCpuMicros();
    if (i >= kWarmUp) {
      t.wall_us.push_back(std::chrono::duration<double, std::micro>(end - start).count());
      t.cpu_us.push_back(cpu_end - cpu);
    }
  }
  return t;
}

std::string SharedLog() {
  const char* env = std::getenv("KICKOFF_SHARED_DATA");
  const std::string dir = env != nullptr ? env : KICKOFF_SOURCE_DIR "/../shared/data";
  return dir + "/20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz";
}

// The probe's figures inside a librcsc program, or why there are none.
void InAgent(const std::string& model_path, const std::string& tmp) {
  const char* prefix = std::getenv("KICKOFF_RCSS_PREFIX");
  if (prefix == nullptr || *prefix == '\0') {
    std::printf("kit.agent_predict_high_us: skipped (KICKOFF_RCSS_PREFIX is not set)\n");
    return;
  }
  kickoff::testing::LogRecorder r(2500);
  if (!kickoff::testing::WriteProbeInput(SharedLog(), tmp + ".input", &r)) {
    std::printf("kit.agent_predict_high_us: skipped (no ../shared/data log)\n");
    return;
  }
  const std::string p = prefix;
  const std::string probe = tmp + ".probe";
  const std::string build = "c++ -std=c++17 -O2 -I" + p + "/include -I" KICKOFF_SOURCE_DIR " " +
                            KICKOFF_SOURCE_DIR "/tests/real/kit_probe.cc -o " + probe + " -L" + p +
                            "/lib -lrcsc -lz -Wl,-rpath," + p + "/lib";
  const std::string run = probe + " l " +
                          std::to_string(kickoff::testing::AlwaysPresent(r.shows, 'l')) + " " +
                          tmp + ".input " + tmp + ".out " + model_path + " 2>/dev/null";
  long calls = 0;
  double median = 0, p99 = 0, cpu_median = 0, cpu_p99 = 0;
  FILE* out = std::system(build.c_str()) == 0 ? popen(run.c_str(), "r") : nullptr;
  const bool ok =
      out != nullptr &&
      std::fscanf(out, "calls %ld us_median %lf us_p99 %lf cpu_us_median %lf cpu_us_p99 %lf",
                  &calls, &median, &p99, &cpu_median, &cpu_p99) == 5;
  if (out != nullptr) {
    pclose(out);
  }
  for (const char* ext : {".input", ".probe", ".out"}) {
    std::filesystem::remove(tmp + ext);
  }
  if (!ok) {
    std::printf("kit.agent_predict_high_us: error (the probe did not build or run)\n");
    return;
  }
  std::printf(
      "kit.agent_predict_high_us_median: %.1f us (kit_probe: a real rcsc::WorldModel, "
      "adapter, features and prediction, %ld held cycles)\n",
      median, calls);
  std::printf("kit.agent_predict_high_us_p99: %.1f us (target at most 1000)\n", p99);
  std::printf("kit.agent_predict_high_cpu_us_median: %.1f us\n", cpu_median);
  std::printf("kit.agent_predict_high_cpu_us_p99: %.1f us\n", cpu_p99);
}

}  // namespace

int main() {
  std::string source;
  const std::vector<World> worlds = Worlds(&source);
  const std::string tmp =
      (std::filesystem::temp_directory_path() / ("kit_bench." + std::to_string(getpid()))).string();
  const std::string model_path = tmp + ".model";
  std::vector<int> sizes = {kickoff_librcsc::kHighFeatureCount};
  sizes.insert(sizes.end(), kickoff::train_defaults::kHidden.begin(),
               kickoff::train_defaults::kHidden.end());
  sizes.push_back(11);
  if (!kickoff::trainer::Mlp(sizes, 1).Save(model_path, "high", "bench").ok()) {
    std::printf("kit.predict_high_us: error cannot write %s\n", model_path.c_str());
    return 1;
  }
  kickoff_librcsc::ReceiverPredictor model(model_path);
  if (!model.on()) {
    std::printf("kit.predict_high_us: error %s\n", model.why_off().c_str());
    return 1;
  }
  double sink = 0;
  const Times predict =
      Time(worlds, [&](const World& w) { sink += (*model.Predict(w.snapshot, w.passing))[0]; });
  kickoff_librcsc::Features f{};
  const Times features = Time(worlds, [&](const World& w) {
    kickoff_librcsc::ComputeFeatures(w.snapshot, w.passing, &f);
    sink += f[384];
  });
  std::printf(
      "kit.predict_high_us_median: %.1f us (features and one 385-256-64-11 prediction, "
      "%d calls on %s)\n",
      Percentile(predict.wall_us, 0.5), kCalls, source.c_str());
  std::printf("kit.predict_high_us_p99: %.1f us (target at most 1000; max %.1f)\n",
              Percentile(predict.wall_us, 0.99),
              *std::max_element(predict.wall_us.begin(), predict.wall_us.end()));
  std::printf("kit.predict_high_cpu_us_median: %.1f us\n", Percentile(predict.cpu_us, 0.5));
  std::printf("kit.predict_high_cpu_us_p99: %.1f us\n", Percentile(predict.cpu_us, 0.99));
  std::printf("kit.features_us_median: %.2f us\n", Percentile(features.wall_us, 0.5));
  std::printf("kit.features_us_p99: %.2f us\n", Percentile(features.wall_us, 0.99));
  std::fflush(stdout);
  InAgent(model_path, tmp);
  std::filesystem::remove(model_path);
  return sink == 12345.678 ? 2 : 0;  // keeps the calls
}
