// Store figures: bulk enqueue of 100,000 tasks, and lease+complete cycles.
// Both run on a real database file in WAL mode under $TMPDIR.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/headline.h"
#include "db/store.h"

namespace {

using kickoff::TaskKind;
namespace db = kickoff::db;

std::string FreshPath(const char* name) {
  const char* tmp = std::getenv("TMPDIR");
  std::filesystem::path dir = std::filesystem::path(tmp != nullptr ? tmp : "/tmp") /
                              ("kickoff-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::path p = dir / name;
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(p.string() + suffix);
  }
  return p.string();
}

db::NewBatch Batch(int64_t n) {
  db::NewBatch b;
  b.name = "bench";
  b.tasks.reserve(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    b.tasks.push_back({TaskKind::kMatch, i, 0,
                       R"({"index":)" + std::to_string(i) +
                           R"(,"left":"Cyrus2018","right":"Helios2017","seed":123456789})",
                       3});
  }
  return b;
}

void BulkEnqueue(benchmark::State& state) {
  const int64_t n = 100'000;
  db::NewBatch batch = Batch(n);
  int64_t tasks = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto store = db::Store::Open(FreshPath("enqueue.db"));
    if (!store.ok()) {
      state.SkipWithError(store.status().ToString().c_str());
      return;
    }
    state.ResumeTiming();
    auto id = (*store)->CreateBatch(batch, 1);
    if (!id.ok()) {
      state.SkipWithError(id.status().ToString().c_str());
      return;
    }
    tasks += n;
  }
  state.counters["tasks/s"] =
      benchmark::Counter(static_cast<double>(tasks), benchmark::Counter::kIsRate);
}
BENCHMARK(BulkEnqueue)
    ->Name("store.bulk_enqueue_100k")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// full: synchronous = FULL (kickoffd's setting), else NORMAL, measured in
// the same run (the README's Reliability section).
void LeaseComplete(benchmark::State& state, bool full) {
  auto store = db::Store::Open(FreshPath(full ? "lease-full.db" : "lease-normal.db"),
                               full ? db::Database::Sync::kFull : db::Database::Sync::kNormal);
  if (!store.ok()) {
    state.SkipWithError(store.status().ToString().c_str());
    return;
  }
  db::Store& s = **store;
  if (!s.CreateBatch(Batch(20'000), 1).ok()) {
    state.SkipWithError("create batch");
    return;
  }
  int64_t now = 10;
  int64_t cycles = 0;
  for (auto _ : state) {
    auto leased = s.LeaseTasks({"bench-worker", {TaskKind::kMatch}, 1, now, 60'000});
    if (!leased.ok() || leased->empty()) {
      state.SkipWithError("lease failed or queue empty");
      return;
    }
    db::Completion c;
    c.task_id = (*leased)[0].id;
    c.attempt_id = *(*leased)[0].attempt_id;
    c.now = ++now;
    db::MatchResultRow r;
    r.left_team = "Cyrus2018";
    r.right_team = "Helios2017";
    r.left_score = 2;
    r.right_score = 1;
    c.match_result = r;
    c.artifacts.push_back({0, "match.rcg.gz", 5'100'000, std::string(64, 'f'), "artifacts/x", 0});
    if (!s.Complete(c).ok()) {
      state.SkipWithError("complete failed");
      return;
    }
    ++cycles;
  }
  state.counters["cycles/s"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(LeaseComplete, full, true)->Name("store.lease_complete")->Iterations(10'000);
BENCHMARK_CAPTURE(LeaseComplete, normal, false)
    ->Name("store.lease_complete_sync_normal")
    ->Iterations(10'000);

}  // namespace

KICKOFF_BENCHMARK_MAIN();
