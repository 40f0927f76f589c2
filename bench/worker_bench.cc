// Worker figures, with a coordinator and a worker in this process (as in
// `kickoff run`) and minisim matches: the per-match overhead (lease to
// server start; server exit to result stored; medians) and the scaling of a
// 20-match batch from one slot to two. The scaling is the median of three
// rounds of runs (one slot, then two), because a shared machine drifts by
// more than the figure's margin within minutes. Each round also runs the two
// slots unbound (as with --no-pin-cpus), for the figure behind binding each
// slot to its own core. machine.cpu_capacity says how many cores' worth of
// computing the idle machine gives (cpu_capacity.h), five times.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "bench/cpu_capacity.h"
#include "bench/headline.h"
#include "bench/in_process_daemon.h"
#include "client/routes.h"
#include "worker/worker_loop.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct BatchRun {
  double wall_s = 0;
  std::vector<double> lease_to_start_ms;
  std::vector<double> exit_to_stored_ms;
  std::vector<double>
      packed_ms;  // of that: the runner (processes gone, log summarised, logs packed)
  std::vector<double> uploads_ms;  // of that: the artifact uploads
  double cores_busy = 0;           // the machine's, on average over the run (/proc/stat)
  int completed = 0;
};

// Busy and total jiffies of all CPUs, from the first line of /proc/stat.
std::pair<double, double> CpuJiffies() {
  std::ifstream in("/proc/stat");
  std::string line;
  std::getline(in, line);
  std::istringstream f(line.substr(line.find(' ')));
  double v[8] = {};
  for (double& x : v) {
    f >> x;  // user nice system idle iowait irq softirq steal
  }
  const double idle = v[3] + v[4];
  double total = 0;
  for (double x : v) {
    total += x;
  }
  return {total - idle, total};
}

// Runs demo.json's first pairing, 5 rounds with both sides... twice: 20 matches.
BatchRun RunBatch(int slots, bool pin_cpus = true) {
  kickoff::bench::InProcessDaemon daemon("worker-bench");
  const fs::path dir = daemon.dir();
  const kickoff::client::Endpoint ep = daemon.endpoint();

  json spec = kickoff::bench::SourceJson("configs/matchups/demo.json");
  json mus = json::array();
  for (int i = 0; i < 2; ++i) {
    json m = spec["matchups"][i];
    m["rounds"] = 5;
    mus.push_back(m);
  }
  spec["matchups"] = mus;
  json body = {{"spec", spec},
               {"teams", kickoff::bench::SourceJson("configs/teams/minisim.json")},
               {"server", kickoff::bench::SourceJson("configs/servers/minisim.json")}};
  kickoff::worker::PosixLauncher launcher(kickoff::worker::SelfDirectory());
  kickoff::worker::PortAllocator ports(45000, 46000, (dir / "locks").string());
  kickoff::worker::WorkerOptions wo;
  wo.name = "bench";
  wo.slots = slots;
  wo.work_dir = (dir / "work").string();
  wo.poll = std::chrono::milliseconds(20);
  wo.pin_cpus = pin_cpus;  // true: as kickoff-worker and kickoff run do by default
  BatchRun out;
  {
    kickoff::worker::Worker worker(ep, wo, launcher, ports, nullptr);
    kickoff::client::ApiClient api(ep);
    auto t0 = std::chrono::steady_clock::now();
    const auto [busy0, total0] = CpuJiffies();
    auto r = api.Call("POST", kickoff::client::routes::Batches(), body);
    std::thread wt([&] { worker.Run(); });
    const std::string id = r.ok() ? std::to_string((*r)["id"].get<int64_t>()) : "0";
    while (r.ok()) {
      auto s = api.Call("GET", kickoff::client::routes::Batch(id));
      if (!s.ok() || (*s)["state"] != "running") {
        break;
      }
      std::this_thread::sleep_for(
          std::chrono::milliseconds(250));  // light: the matches need the CPUs
    }
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto [busy1, total1] = CpuJiffies();
    out.cores_busy = (busy1 - busy0) / std::max(1.0, total1 - total0) *
                     static_cast<double>(std::thread::hardware_concurrency());
    auto res = api.Call("GET", kickoff::client::routes::BatchResults(id));
    if (res.ok()) {
      for (const json& m : (*res)["matches"]) {
        if (m.value("outcome", "") != "completed") {
          continue;
        }
        ++out.completed;
        const json& t = m["timings"];
        out.lease_to_start_ms.push_back(static_cast<double>(
            t["server_started_at_ms"].get<int64_t>() - t["leased_at_ms"].get<int64_t>()));
        out.exit_to_stored_ms.push_back(static_cast<double>(m["finished_at_ms"].get<int64_t>() -
                                                            t["ended_at_ms"].get<int64_t>()));
        out.packed_ms.push_back(t["after_exit"].value("packed_ms", -1.0));
        out.uploads_ms.push_back(t.value("uploads_ms", -1.0));
      }
    }
    worker.Stop();
    worker.Stop();
    wt.join();
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) {
    return -1;
  }
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void Capacity(benchmark::State& state) {
  constexpr int kRuns = 5;
  std::vector<double> cores, slowest;
  for (auto _ : state) {
    for (int i = 0; i < kRuns; ++i) {
      const kickoff::bench::CpuCapacity c = kickoff::bench::MeasureCpuCapacity();
      if (c.cpus.empty()) {
        state.SkipWithError("cannot bind a thread to each allowed CPU");
        return;
      }
      cores.push_back(c.cores());
      slowest.push_back(c.slowest_alone_share());
    }
  }
  state.counters["CPUs"] = static_cast<double>(std::thread::hardware_concurrency());
  state.counters["cores of capacity, every CPU busy (median of 5)"] = Median(cores);
  state.counters["cores lowest of the 5"] = *std::min_element(cores.begin(), cores.end());
  state.counters["cores highest of the 5"] = *std::max_element(cores.begin(), cores.end());
  state.counters["x slowest CPU alone / fastest alone (median of 5)"] = Median(slowest);
}
BENCHMARK(Capacity)->Name("machine.cpu_capacity")->Iterations(1)->UseRealTime();

void Worker(benchmark::State& state) {
  constexpr int kRounds = 3;
  std::vector<BatchRun> ones, twos, unbound;
  for (auto _ : state) {
    for (int i = 0; i < kRounds; ++i) {
      ones.push_back(RunBatch(1));
      twos.push_back(RunBatch(2));
      unbound.push_back(RunBatch(2, false));
    }
  }
  std::vector<double> starts, stored, packed, uploads, one_s, two_s, ratios, one_busy, two_busy,
      unbound_ratios;
  for (int i = 0; i < kRounds; ++i) {
    if (unbound[i].completed != 20) {
      state.SkipWithError("not every match completed");
      return;
    }
    unbound_ratios.push_back(unbound[i].wall_s / ones[i].wall_s);
    for (const BatchRun* run : {&ones[i], &twos[i]}) {
      if (run->completed != 20) {
        state.SkipWithError("not every match completed");
        return;
      }
      starts.insert(starts.end(), run->lease_to_start_ms.begin(), run->lease_to_start_ms.end());
      stored.insert(stored.end(), run->exit_to_stored_ms.begin(), run->exit_to_stored_ms.end());
      packed.insert(packed.end(), run->packed_ms.begin(), run->packed_ms.end());
      uploads.insert(uploads.end(), run->uploads_ms.begin(), run->uploads_ms.end());
    }
    one_busy.push_back(ones[i].cores_busy);
    two_busy.push_back(twos[i].cores_busy);
    one_s.push_back(ones[i].wall_s);
    two_s.push_back(twos[i].wall_s);
    ratios.push_back(twos[i].wall_s / ones[i].wall_s);
    const std::string round = "round " + std::to_string(i + 1);
    state.counters["x " + round] = ratios.back();
    state.counters["x " + round + ", slots unbound"] = unbound_ratios.back();
  }
  state.counters["ms lease to server start (median)"] = Median(starts);
  state.counters["ms server exit to result stored (median)"] = Median(stored);
  state.counters["ms of it in the runner (median)"] = Median(packed);
  state.counters["ms of it uploading (median)"] = Median(uploads);
  state.counters["s with 1 slot (median of 3)"] = Median(one_s);
  state.counters["s with 2 slots (median of 3)"] = Median(two_s);
  state.counters["cores busy with 1 slot (median of 3)"] = Median(one_busy);
  state.counters["cores busy with 2 slots (median of 3)"] = Median(two_busy);
  state.counters["x (2-slot time / 1-slot time, median of 3 pairs)"] = Median(ratios);
  state.counters["x lowest of the 3 pairs"] = *std::min_element(ratios.begin(), ratios.end());
  state.counters["x highest of the 3 pairs"] = *std::max_element(ratios.begin(), ratios.end());
  state.counters["x with the 2 slots unbound (median of 3 pairs)"] = Median(unbound_ratios);
}
BENCHMARK(Worker)->Name("worker.batch_20")->Iterations(1)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
