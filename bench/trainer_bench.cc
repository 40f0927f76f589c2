// Training figure: 50,000 samples of 385 features (the high level), the
// default network (256 then 64 hidden), 20 epochs, on this machine (issue
// target: at most 60 s on 2 cores). The samples are synthetic with a
// learnable label (a fixed random teacher), so that the figure does not
// depend on a dataset being at hand; the cost depends only on the sizes.
// A second figure trains on possession samples of the real rcssserver 19 log
// of ../shared/data (when it is there), its rows repeated to 50,000 over 200
// matches: the same cost on the values of real play.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "analysis/dataset_writer.h"
#include "bench/headline.h"
#include "trainer/dataset.h"
#include "trainer/mlp.h"

namespace {

using namespace kickoff::trainer;

Dataset Synthetic(int rows, int features, int logs) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  std::normal_distribution<float> n(0, 1);
  std::vector<float> teacher(static_cast<size_t>(features * kClasses));
  for (float& v : teacher) {
    v = n(rng);
  }
  Dataset d;
  d.features = features;
  for (int l = 0; l < logs; ++l) {
    d.logs.push_back("log" + std::to_string(l));
  }
  d.x.resize(static_cast<size_t>(rows) * static_cast<size_t>(features));
  for (int r = 0; r < rows; ++r) {
    float* x = d.x.data() + static_cast<size_t>(r) * static_cast<size_t>(features);
    for (int f = 0; f < features; ++f) {
      x[f] = u(rng);
    }
    int best = 0;
    float best_s = -1e30f;
    for (int k = 0; k < kClasses; ++k) {
      float s = 0;
      for (int f = 0; f < features; ++f) {
        s += teacher[static_cast<size_t>(k * features + f)] * (x[f] - 0.5f);
      }
      if (s > best_s) {
        best_s = s;
        best = k;
      }
    }
    d.label.push_back(best);
    d.passer.push_back(best == 0 ? 2 : 1);
    d.group.push_back(r % logs);
  }
  return d;
}

// Trains on all of d's rows for 20 epochs (the validation pass after each
// epoch runs on a tenth of the matches).
void TrainAll(benchmark::State& state, const Dataset& d) {
  Split s = SplitByMatch(d, 0.1, 0.0, 1);
  s.train.clear();
  for (int64_t r = 0; r < d.rows(); ++r) {
    s.train.push_back(r);
  }
  TrainConfig c;
  c.epochs = 20;
  c.patience = 20;
  double seconds = 0;
  for (auto _ : state) {
    Mlp m;
    auto start = std::chrono::steady_clock::now();
    auto r = Train(d, s, c, &m);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!r.ok()) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["s"] = seconds / n;
  state.counters["samples/s"] = static_cast<double>(d.rows()) * 20 * n / seconds;
}

void Train50k(benchmark::State& state) {
  // All 50,000 are trained on (the split is by match in real use).
  TrainAll(state, Synthetic(50'000, 385, 200));
}
BENCHMARK(Train50k)->Name("trainer.train_50k_385_20_epochs")->Iterations(1)->UseRealTime();

// The real log's possession samples (both teams, level high), repeated to
// 50,000 rows in 200 matches.
void Train50kPossession(benchmark::State& state) {
  namespace fs = std::filesystem;
  const char* env = std::getenv("KICKOFF_SHARED_DATA");
  const std::string log =
      (env != nullptr ? env : std::string(KICKOFF_SOURCE_DIR) + "/../shared/data") +
      std::string("/20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
  if (!fs::exists(log)) {
    state.SkipWithError("no real log");
    return;
  }
  const fs::path dir =
      fs::temp_directory_path() / ("kickoff-bench-train-" + std::to_string(getpid()));
  kickoff::analysis::ExtractOptions o;
  o.out_dir = dir.string();
  o.levels = {kickoff::FeatureLevel::kHigh};
  o.sampling = {kickoff::Sampling::kPossession};
  auto r = kickoff::analysis::ExtractLog(log, o);
  std::vector<std::string> paths;
  for (const auto& shard : r.ok() ? r->shards : std::vector<kickoff::analysis::ShardInfo>{}) {
    paths.push_back(shard.path);
  }
  auto real = LoadShards(paths, kickoff::FeatureLevel::kHigh);
  fs::remove_all(dir);
  if (!real.ok() || real->rows() == 0) {
    state.SkipWithError(r.ok() ? real.status().message().c_str() : r.status().message().c_str());
    return;
  }
  Dataset d;
  d.features = real->features;
  for (int l = 0; l < 200; ++l) {
    d.logs.push_back("log" + std::to_string(l));
  }
  for (int64_t i = 0; i < 50'000; ++i) {
    const int64_t k = i % real->rows();
    d.x.insert(d.x.end(), real->row(k), real->row(k) + real->features);
    d.label.push_back(real->label[static_cast<size_t>(k)]);
    d.passer.push_back(real->passer[static_cast<size_t>(k)]);
    d.group.push_back(static_cast<int>(i % 200));
  }
  state.counters["real rows"] = static_cast<double>(real->rows());
  TrainAll(state, d);
}
BENCHMARK(Train50kPossession)
    ->Name("trainer.train_50k_possession_385_20_epochs")
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
