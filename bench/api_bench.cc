// Coordinator figures over real HTTP on loopback: lease+complete round trips,
// the submission of a 10,000-match batch, and the status of that batch.
// kickoffd's server runs in this process on its own thread, as in `kickoff run`.
#include <chrono>
#include <filesystem>
#include <thread>

#include "bench/headline.h"
#include "bench/in_process_daemon.h"
#include "client/routes.h"
#include "core/match_spec.h"

namespace {

using kickoff::bench::InProcessDaemon;
using kickoff::bench::SourceJson;
using nlohmann::json;

json Body(int64_t rounds) {
  json spec = SourceJson("configs/matchups/demo.json");
  json m = spec["matchups"][0];
  m["rounds"] = rounds;
  spec["matchups"] = json::array({m});
  spec.erase("report");
  json teams = SourceJson("configs/teams/minisim.json");
  json server = SourceJson("configs/servers/minisim.json");
  return {{"spec", spec}, {"teams", teams}, {"server", server}};
}

void LeaseComplete(benchmark::State& state) {
  InProcessDaemon d("api-bench");
  kickoff::client::ApiClient api(d.endpoint());
  if (auto r = api.Call("POST", kickoff::client::routes::Batches(), Body(5000)); !r.ok()) {
    state.SkipWithError(r.status().ToString().c_str());
    return;
  }
  int64_t cycles = 0;
  for (auto _ : state) {
    auto lease = api.Call("POST", kickoff::client::routes::Lease(),
                          json{{"worker", "bench"}, {"kinds", {"match"}}, {"slots", 1}});
    if (!lease.ok() || (*lease)["tasks"].empty()) {
      state.SkipWithError("lease failed");
      return;
    }
    const json& t = (*lease)["tasks"][0];
    auto done = api.Call(
        "POST", kickoff::client::routes::TaskAction(t["id"].get<int64_t>(), "complete"),
        json{{"attempt_id", t["attempt_id"]},
             {"success", true},
             {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}}});
    if (!done.ok()) {
      state.SkipWithError(done.status().ToString().c_str());
      return;
    }
    ++cycles;
  }
  state.counters["round trips/s"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}
BENCHMARK(LeaseComplete)->Name("api.lease_complete_http")->Iterations(2000)->UseRealTime();

void SubmitAndStatus(benchmark::State& state) {
  InProcessDaemon d("api-bench");
  kickoff::client::ApiClient api(d.endpoint());
  const json body = Body(5000);  // one pairing, both sides: 10,000 matches
  double submit_ms = 0, status_ms = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    auto r = api.Call("POST", kickoff::client::routes::Batches(), body);
    auto t1 = std::chrono::steady_clock::now();
    if (!r.ok() || (*r)["matches"] != 10000) {
      state.SkipWithError(r.ok() ? "wrong match count" : r.status().ToString().c_str());
      return;
    }
    auto s =
        api.Call("GET", kickoff::client::routes::Batch(std::to_string((*r)["id"].get<int64_t>())));
    auto t2 = std::chrono::steady_clock::now();
    if (!s.ok()) {
      state.SkipWithError("status failed");
      return;
    }
    submit_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    status_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  state.counters["ms submit"] = submit_ms / static_cast<double>(state.iterations());
  state.counters["ms status"] = status_ms / static_cast<double>(state.iterations());
}
BENCHMARK(SubmitAndStatus)->Name("api.batch_10k")->Iterations(3)->UseRealTime();

// The expansion of 100,000 matches into their order, sides and seeds, as
// 25,000 matchups of 4 rounds and as 1 matchup of 100,000: it was O(matches
// x matchups) (11.4 s against 6.1 s through a whole submission, issue 19),
// and is one comparison per distinct matchup size now.
void Expand(benchmark::State& state) {
  auto spec_of = [](int64_t matchups, int64_t rounds) {
    kickoff::BatchSpec b;
    b.name = "expand";
    for (int64_t i = 0; i < matchups; ++i) {
      kickoff::MatchupSpec m;
      m.left = "L" + std::to_string(i);
      m.right = "R" + std::to_string(i);
      m.rounds = rounds;
      b.matchups.push_back(m);
    }
    return b;
  };
  const kickoff::BatchSpec many = spec_of(25'000, 4), one = spec_of(1, 100'000);
  double many_ms = 0, one_ms = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(kickoff::ExpandBatch(many));
    auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(kickoff::ExpandBatch(one));
    auto t2 = std::chrono::steady_clock::now();
    many_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    one_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  state.counters["ms 25000x4"] = many_ms / static_cast<double>(state.iterations());
  state.counters["ms 1x100000"] = one_ms / static_cast<double>(state.iterations());
}
BENCHMARK(Expand)->Name("core.expand_100k")->Iterations(5)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
