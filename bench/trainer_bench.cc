// Training figure: 50,000 samples of 385 features (the high level), the
// default network (256 then 64 hidden), 20 epochs, on this machine (issue
// target: at most 60 s on 2 cores). The samples are synthetic with a
// learnable label (a fixed random teacher), so that the figure does not
// depend on a dataset being at hand; the cost depends only on the sizes.
#include <chrono>
#include <random>

#include "bench/headline.h"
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

void Train50k(benchmark::State& state) {
  Dataset d = Synthetic(50'000, 385, 200);
  // All 50,000 are trained on (the split is by match in real use; here the
  // validation pass after each epoch runs on a tenth of the matches).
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
  state.counters["samples/s"] = 50'000.0 * 20 * n / seconds;
}
BENCHMARK(Train50k)->Name("trainer.train_50k_385_20_epochs")->Iterations(1)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
