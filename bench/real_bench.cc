// Real-stack figures (issue 18): full rcssserver 19 matches of helios-base
// against itself, from the prefix in KICKOFF_RCSS_PREFIX, with a coordinator
// and a worker in this process (as `kickoff run`), through the shipped
// configs/servers/rcssserver19.json and configs/teams/rcss-prefix.json.
// `real.batch` plays the same batch with 1 slot, with 2 slots bound to a core
// each (the default) and with 2 slots unbound (--no-pin-cpus), and prints
// matches per hour, the CPU-seconds of a match (server and each team: whole
// process trees, worker/process.h), the machine's CPU limit for such matches
// (cores x 3600 / CPU-s per match) and the share of it each mode reached, and
// the per-match overhead (lease to server start, server exit to result
// stored, and of that the runner's part and the uploads; medians). Without
// KICKOFF_RCSS_PREFIX it prints one line saying why.
// KICKOFF_REAL_BENCH_MATCHES sets the matches per batch (default 8; even).
//
// `real.model_cost` (issue 38) plays cyrus2018-real, marking with a
// receiver model (Eq. 2: the kit's features and a high-level prediction for
// each cycle an opponent holds the ball), against cyrus2017-real (Eq. 1, no
// model) in one batch with both sides (configs/teams/rcss-kickoff.json and
// PREFIX/teams/cyrus2dbase-kickoff from integrations/cyrus2dbase/build.sh),
// 2 slots bound, and prints each team's CPU-seconds per match: what the model
// costs a team's cycle budget. The model is a 385-256-64-11 network of
// untrained weights, as costly as a trained one.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "bench/headline.h"
#include "bench/in_process_daemon.h"
#include "client/routes.h"
#include "trainer/mlp.h"
#include "worker/worker_loop.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct BatchRun {
  double wall_s = 0;
  int completed = 0;
  std::vector<double> server_cpu, left_cpu, right_cpu;
  std::vector<double> lease_to_start_ms, exit_to_stored_ms;
  // Of exit to stored: the runner's part (teams gone, logs summarised and
  // packed: timings.after_exit.packed_ms) and the uploads (timings.uploads_ms).
  std::vector<double> packed_ms, uploads_ms;
  std::vector<double> teams_left_ms;   // of the runner's part: until the teams were gone or stopped
  std::vector<std::string> left_team;  // of each completed match, as cpu_seconds.left
};

int Matches() {
  const char* n = std::getenv("KICKOFF_REAL_BENCH_MATCHES");
  const int v = n == nullptr ? 8 : std::atoi(n);
  return std::max(2, v - v % 2);
}

// A batch of Matches() matches, left against right with both sides, of the
// teams in `teams`.
json BatchBody(const std::string& left, const std::string& right, const json& teams,
               bool pin_cpus) {
  json spec = {
      {"name", "real-bench"},
      {"server", {{"profile", "rcssserver19"}}},
      {"matchups",
       json::array(
           {{{"left", left}, {"right", right}, {"rounds", Matches() / 2}, {"swap_sides", true}}})},
      {"limits", {{"attempts", 1}}}};
  // The bound and unbound modes set pin_cpus over the shipped profile's.
  json server = kickoff::bench::SourceJson("configs/servers/rcssserver19.json");
  server["pin_cpus"] = pin_cpus;
  return {{"spec", spec}, {"teams", teams}, {"server", server}};
}

BatchRun RunBatch(int slots, bool pin_cpus, const json& body) {
  kickoff::bench::InProcessDaemon daemon("real-bench");
  const fs::path dir = daemon.dir();
  kickoff::worker::PosixLauncher launcher(kickoff::worker::SelfDirectory());
  kickoff::worker::PortAllocator ports(46000, 47000, (dir / "locks").string());
  kickoff::worker::WorkerOptions wo;
  wo.name = "real-bench";
  wo.slots = slots;
  wo.work_dir = (dir / "work").string();
  wo.pin_cpus = pin_cpus;
  BatchRun out;
  kickoff::worker::Worker worker(daemon.endpoint(), wo, launcher, ports, nullptr);
  kickoff::client::ApiClient api(daemon.endpoint());
  const auto t0 = std::chrono::steady_clock::now();
  auto r = api.Call("POST", kickoff::client::routes::Batches(), body);
  std::thread wt([&] { worker.Run(); });
  const std::string id = r.ok() ? std::to_string((*r)["id"].get<int64_t>()) : "0";
  while (r.ok()) {
    auto s = api.Call("GET", kickoff::client::routes::Batch(id));
    if (!s.ok() || (*s)["state"] != "running") {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (auto res = api.Call("GET", kickoff::client::routes::BatchResults(id)); res.ok()) {
    for (const json& m : (*res)["matches"]) {
      if (m.value("outcome", "") != "completed") {
        continue;
      }
      ++out.completed;
      out.left_team.push_back(m.value("left", ""));
      const json& cpu = m["provenance"]["cpu_seconds"];
      out.server_cpu.push_back(cpu.value("server", 0.0));
      out.left_cpu.push_back(cpu.value("left", 0.0));
      out.right_cpu.push_back(cpu.value("right", 0.0));
      const json& t = m["timings"];
      out.lease_to_start_ms.push_back(static_cast<double>(t["server_started_at_ms"].get<int64_t>() -
                                                          t["leased_at_ms"].get<int64_t>()));
      out.exit_to_stored_ms.push_back(static_cast<double>(m["finished_at_ms"].get<int64_t>() -
                                                          t["ended_at_ms"].get<int64_t>()));
      out.packed_ms.push_back(t["after_exit"].value("packed_ms", -1.0));
      out.teams_left_ms.push_back(t["after_exit"].value("teams_left_ms", -1.0));
      out.uploads_ms.push_back(t.value("uploads_ms", -1.0));
    }
  }
  worker.Stop();
  worker.Stop();
  wt.join();
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) {
    return -1;
  }
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) {
    sum += x;
  }
  return v.empty() ? -1 : sum / static_cast<double>(v.size());
}

void RealBatch(benchmark::State& state) {
  if (std::getenv("KICKOFF_RCSS_PREFIX") == nullptr) {
    state.SkipWithError("KICKOFF_RCSS_PREFIX is not set: no real stack to measure");
    return;
  }
  const int n = Matches();
  const json teams = kickoff::bench::SourceJson("configs/teams/rcss-prefix.json");
  BatchRun one, two, unbound;
  for (auto _ : state) {
    one = RunBatch(1, true, BatchBody("HeliosBase", "HeliosBaseOpponent", teams, true));
    two = RunBatch(2, true, BatchBody("HeliosBase", "HeliosBaseOpponent", teams, true));
    unbound = RunBatch(2, false, BatchBody("HeliosBase", "HeliosBaseOpponent", teams, false));
  }
  for (const BatchRun* run : {&one, &two, &unbound}) {
    if (run->completed != n) {
      state.SkipWithError("not every match completed");
      return;
    }
  }
  std::vector<double> server, left, right, starts, stored, packed, uploads, teams_left;
  for (const BatchRun* run : {&one, &two, &unbound}) {
    server.insert(server.end(), run->server_cpu.begin(), run->server_cpu.end());
    left.insert(left.end(), run->left_cpu.begin(), run->left_cpu.end());
    right.insert(right.end(), run->right_cpu.begin(), run->right_cpu.end());
    starts.insert(starts.end(), run->lease_to_start_ms.begin(), run->lease_to_start_ms.end());
    stored.insert(stored.end(), run->exit_to_stored_ms.begin(), run->exit_to_stored_ms.end());
    packed.insert(packed.end(), run->packed_ms.begin(), run->packed_ms.end());
    uploads.insert(uploads.end(), run->uploads_ms.begin(), run->uploads_ms.end());
    teams_left.insert(teams_left.end(), run->teams_left_ms.begin(), run->teams_left_ms.end());
  }
  const double cpu_per_match = Mean(server) + Mean(left) + Mean(right);
  const double cores = static_cast<double>(std::thread::hardware_concurrency());
  const double limit = cores * 3600.0 / cpu_per_match;
  auto per_hour = [&](const BatchRun& r) { return n * 3600.0 / r.wall_s; };
  state.counters["matches in each batch"] = n;
  state.counters["matches/h with 1 slot"] = per_hour(one);
  state.counters["matches/h with 2 slots bound"] = per_hour(two);
  state.counters["matches/h with 2 slots unbound"] = per_hour(unbound);
  state.counters["CPU-s per match (mean)"] = cpu_per_match;
  state.counters["CPU-s of the server per match (mean)"] = Mean(server);
  state.counters["CPU-s of the left team per match (mean)"] = Mean(left);
  state.counters["CPU-s of the right team per match (mean)"] = Mean(right);
  state.counters["matches/h CPU limit (cores x 3600 / CPU-s per match)"] = limit;
  state.counters["x of the limit with 1 slot"] = per_hour(one) / limit;
  state.counters["x of the limit with 2 slots bound"] = per_hour(two) / limit;
  state.counters["x of the limit with 2 slots unbound"] = per_hour(unbound) / limit;
  state.counters["ms lease to server start (median)"] = Median(starts);
  state.counters["ms server exit to result stored (median)"] = Median(stored);
  state.counters["ms of it in the runner: teams gone, logs summarised and packed (median)"] =
      Median(packed);
  state.counters["ms of the runner's part until the teams were gone (median)"] = Median(teams_left);
  state.counters["ms of it uploading the artifacts (median)"] = Median(uploads);
}
BENCHMARK(RealBatch)->Name("real.batch")->Iterations(1)->UseRealTime();

// cyrus2018-real with a model file of its own (its model_argv filled here,
// as a batch's worker fills it) against cyrus2017-real.
void ModelCost(benchmark::State& state) {
  const char* prefix = std::getenv("KICKOFF_RCSS_PREFIX");
  if (prefix == nullptr) {
    state.SkipWithError("KICKOFF_RCSS_PREFIX is not set: no real stack to measure");
    return;
  }
  if (!fs::exists(fs::path(prefix) / "teams/cyrus2dbase-kickoff/start.sh")) {
    state.SkipWithError(
        "no PREFIX/teams/cyrus2dbase-kickoff: run integrations/cyrus2dbase/build.sh");
    return;
  }
  const fs::path model =
      fs::temp_directory_path() / ("kickoff-model-cost-" + std::to_string(::getpid()) + ".model");
  if (!kickoff::trainer::Mlp({385, 256, 64, 11}, 1)
           .Save(model.string(), "high", "CYRUS2017")
           .ok()) {
    state.SkipWithError("cannot write the model file");
    return;
  }
  json teams = kickoff::bench::SourceJson("configs/teams/rcss-kickoff.json");
  for (json& t : teams["teams"]) {
    if (t["name"] == "cyrus2018-real") {
      for (const json& a : t["model_argv"]) {
        t["argv"].push_back(a == "{model}" ? json(model.string()) : a);
      }
      t.erase("model_argv");
    }
  }
  BatchRun run;
  for (auto _ : state) {
    run = RunBatch(2, true, BatchBody("cyrus2018-real", "cyrus2017-real", teams, true));
  }
  fs::remove(model);
  if (run.completed != Matches()) {
    state.SkipWithError("not every match completed");
    return;
  }
  std::vector<double> with_model, without, server;
  for (size_t i = 0; i < run.left_team.size(); ++i) {
    const bool model_left = run.left_team[i] == "cyrus2018-real";
    (model_left ? with_model : without).push_back(run.left_cpu[i]);
    (model_left ? without : with_model).push_back(run.right_cpu[i]);
  }
  state.counters["matches"] = run.completed;
  state.counters["CPU-s per match of cyrus2018-real (model, Eq. 2; mean)"] = Mean(with_model);
  state.counters["CPU-s per match of cyrus2017-real (no model, Eq. 1; mean)"] = Mean(without);
  state.counters["x cyrus2018-real / cyrus2017-real"] = Mean(with_model) / Mean(without);
  state.counters["CPU-s of the server per match (mean)"] = Mean(run.server_cpu);
}
BENCHMARK(ModelCost)->Name("real.model_cost")->Iterations(1)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
