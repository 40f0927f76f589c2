// Dataset figures: reading one full 6000-cycle game log and writing the
// shards of all three levels for both teams (issue target: at most 0.25 s and
// 50 MB peak memory), with pass samples, possession samples, or both in one
// read. Runs on a fresh minisim match and, when ../shared/data is next to
// the checkout, on the real rcssserver 19 log (gzip). The peak RSS is the
// process's, so a later figure is at least an earlier one.
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/dataset_writer.h"
#include "analysis/line_reader.h"
#include "bench/headline.h"
#include "bench/minisim_match.h"

namespace {

namespace fs = std::filesystem;
using kickoff::analysis::ExtractLog;
using kickoff::analysis::ExtractOptions;

// Bytes of the log once decompressed.
int64_t TextBytes(const std::string& path) {
  auto r = kickoff::analysis::LineReader::Open(path);
  if (!r.ok()) {
    return 0;
  }
  std::string line;
  bool complete;
  int64_t n = 0;
  while ((*r)->Next(&line, &complete)) {
    n += static_cast<int64_t>(line.size()) + 1;
  }
  return n;
}

void Extract(benchmark::State& state, const std::string& log, const fs::path& out,
             std::vector<kickoff::Sampling> sampling = {kickoff::Sampling::kPass}) {
  if (log.empty() || !fs::exists(log)) {
    state.SkipWithError("no log");
    return;
  }
  const int64_t bytes = TextBytes(log);
  int64_t samples = 0;
  double seconds = 0;
  for (auto _ : state) {
    fs::remove_all(out);
    ExtractOptions o;
    o.out_dir = out.string();
    o.sampling = sampling;
    auto start = std::chrono::steady_clock::now();
    auto r = ExtractLog(log, o);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!r.ok()) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    for (const auto& shard : r->shards) {
      samples += shard.level == kickoff::FeatureLevel::kLow ? shard.samples : 0;
    }
  }
  fs::remove_all(out);
  const double n = static_cast<double>(state.iterations());
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["s"] = seconds / n;
  state.counters["MB/s"] = static_cast<double>(bytes) * n / seconds / 1e6;
  state.counters["samples/s"] = static_cast<double>(samples) / seconds;
  state.counters["MB peak RSS"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}

fs::path Scratch() {
  return fs::temp_directory_path() / ("kickoff-bench-extract-" + std::to_string(getpid()));
}

void MinisimLog(benchmark::State& state) {
  static std::string log;
  if (log.empty()) {
    int port = 42000;
    if (kickoff::bench::PlayMinisimMatch(Scratch() / "match", &port) >= 0) {
      for (const auto& e : fs::directory_iterator(Scratch() / "match" / "logs")) {
        if (e.path().extension() == ".rcg") {
          log = e.path().string();
        }
      }
    }
  }
  Extract(state, log, Scratch() / "out");
}
BENCHMARK(MinisimLog)->Name("extract.minisim_full_log_all_levels")->Iterations(5)->UseRealTime();

std::string RealLogPath() {
  const char* env = std::getenv("KICKOFF_SHARED_DATA");
  const std::string dir =
      env != nullptr ? env : std::string(KICKOFF_SOURCE_DIR) + "/../shared/data";
  return dir + "/20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz";
}

void RealLog(benchmark::State& state) { Extract(state, RealLogPath(), Scratch() / "out"); }
BENCHMARK(RealLog)->Name("extract.rcssserver19_log_gz_all_levels")->Iterations(5)->UseRealTime();

void RealLogPossession(benchmark::State& state) {
  Extract(state, RealLogPath(), Scratch() / "out", {kickoff::Sampling::kPossession});
}
BENCHMARK(RealLogPossession)
    ->Name("extract.rcssserver19_log_gz_all_levels_possession")
    ->Iterations(5)
    ->UseRealTime();

void RealLogBoth(benchmark::State& state) {
  Extract(state, RealLogPath(), Scratch() / "out",
          {kickoff::Sampling::kPass, kickoff::Sampling::kPossession});
}
BENCHMARK(RealLogBoth)
    ->Name("extract.rcssserver19_log_gz_all_levels_pass_and_possession")
    ->Iterations(5)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  kickoff::bench::HeadlineReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  fs::remove_all(Scratch());
  return 0;
}
