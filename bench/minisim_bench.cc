// minisim figures: the wall time of one full regulation match (6000 cycles,
// synch mode, two minisim-teams), from starting the server to its exit, with
// the options of configs/servers/minisim.json; and the same match with all
// three processes on one core, under the normal policy and under SCHED_BATCH
// (what a worker slot pinned to one core does).
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "bench/headline.h"
#include "bench/minisim_match.h"

namespace {

void FullMatch(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("kickoff-bench-match-" + std::to_string(getpid()));
  double seconds = 0;
  int port = 41000;
  for (auto _ : state) {
    const double s = kickoff::bench::PlayMinisimMatch(dir, &port);
    if (s < 0) {
      state.SkipWithError("minisim failed");
      break;
    }
    seconds += s;
  }
  std::filesystem::remove_all(dir);
  state.counters["s"] = seconds / static_cast<double>(state.iterations());
}
BENCHMARK(FullMatch)->Name("minisim.full_match_wall")->Iterations(3)->UseRealTime();

double Seconds(const timeval& t) {
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) / 1e6;
}

// Three matches each way, alternating, so that drift of the machine hits both.
void OneCore(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("kickoff-bench-core-" + std::to_string(getpid()));
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  sched_getaffinity(0, sizeof allowed, &allowed);
  int cpu = 0;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    cpu = CPU_ISSET(c, &allowed) ? c : cpu;  // the last one
  }
  struct Totals {
    double wall = 0, cpu = 0, switches = 0;
  } totals[2];
  int port = 41300;
  for (auto _ : state) {
    for (int batch = 0; batch < 2; ++batch) {
      rusage before{}, after{};
      getrusage(RUSAGE_CHILDREN, &before);
      const double s = kickoff::bench::PlayMinisimMatch(dir, &port, {cpu, batch == 1});
      getrusage(RUSAGE_CHILDREN, &after);
      if (s < 0) {
        state.SkipWithError("minisim failed");
        return;
      }
      totals[batch].wall += s;
      totals[batch].cpu += Seconds(after.ru_utime) - Seconds(before.ru_utime) +
                           Seconds(after.ru_stime) - Seconds(before.ru_stime);
      totals[batch].switches += static_cast<double>(after.ru_nvcsw - before.ru_nvcsw +
                                                    after.ru_nivcsw - before.ru_nivcsw);
    }
  }
  std::filesystem::remove_all(dir);
  const double n = static_cast<double>(state.iterations());
  state.counters["s a match, normal policy"] = totals[0].wall / n;
  state.counters["s a match, SCHED_BATCH"] = totals[1].wall / n;
  state.counters["CPU-s a match, normal policy"] = totals[0].cpu / n;
  state.counters["CPU-s a match, SCHED_BATCH"] = totals[1].cpu / n;
  state.counters["context switches a match, normal policy"] = totals[0].switches / n;
  state.counters["context switches a match, SCHED_BATCH"] = totals[1].switches / n;
}
BENCHMARK(OneCore)->Name("minisim.one_core_match")->Iterations(3)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
