// minisim figure: the wall time of one full regulation match (6000 cycles,
// synch mode, two minisim-teams), from starting the server to its exit, with
// the options of configs/servers/minisim.json.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "bench/headline.h"
#include "bench/minisim_match.h"

namespace {

void FullMatch(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("kickoff-bench-match-" + std::to_string(getpid()));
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

}  // namespace

KICKOFF_BENCHMARK_MAIN();
