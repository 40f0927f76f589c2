// A Google Benchmark reporter that prints every figure as one
// "name: value unit" line, the format scripts/bench.sh collects.
//
// A benchmark states its figures as counters whose name is the unit, e.g.
// state.counters["tasks/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
// and is named after the figure ("store.bulk_enqueue_100k").
#ifndef KICKOFF_BENCH_HEADLINE_H_
#define KICKOFF_BENCH_HEADLINE_H_

#include <benchmark/benchmark.h>

#include <cstdio>

namespace kickoff::bench {

class HeadlineReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) {
        std::printf("%s: error %s\n", run.run_name.function_name.c_str(),
                    run.error_message.c_str());
        continue;
      }
      for (const auto& [unit, counter] : run.counters) {
        const char* fmt = counter.value >= 100 ? "%s: %.0f %s\n" : "%s: %.2f %s\n";
        std::printf(fmt, run.run_name.function_name.c_str(), counter.value, unit.c_str());
      }
    }
    std::fflush(stdout);
  }
};

}  // namespace kickoff::bench

// Use instead of BENCHMARK_MAIN().
#define KICKOFF_BENCHMARK_MAIN()                  \
  int main(int argc, char** argv) {               \
    benchmark::Initialize(&argc, argv);           \
    kickoff::bench::HeadlineReporter reporter;    \
    benchmark::RunSpecifiedBenchmarks(&reporter); \
    benchmark::Shutdown();                        \
    return 0;                                     \
  }

#endif  // KICKOFF_BENCH_HEADLINE_H_
