// The crash matrix: for every failpoint in the sources (core/failpoint.h), a
// small real batch (minisim matches, extraction, training and a match with
// the fresh model, once with uploads and once with a shared artifact root)
// in which the process that owns the failpoint crashes there once, is
// started again, and the batch finishes. Then the invariants:
//  - every task ends with exactly one result (done, one row per match);
//  - every artifact row names a file that exists with its recorded size and
//    sha256;
//  - no file under the data directory or the shared root that no row
//    names, once a restart has cleaned the staging area;
//  - the batch's results equal those of the same batch without a crash
//    (the same scores, the same datasets, the same models from the same
//    seeds);
//  - no process of the batch is left.
// The failpoints are found in the sources, so a new one is covered without
// editing this file; one that no run of a mode reaches is skipped for that
// mode, and CrashMatrix.EveryFailpointIsReached fails when a failpoint is
// reached by no mode.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>

#include "core/failpoint.h"
#include "core/sha256.h"
#include "db/store.h"
#include "tests/support/cluster.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

// Every failpoint name in the sources of the programs.
std::vector<std::string> FailpointsInSources() {
  static const std::regex site(R"re(KICKOFF_FAILPOINT(?:_VOID|_HIT)?\("([a-z0-9_.]+)"\))re");
  std::set<std::string> names;
  for (const char* dir :
       {"core", "db", "analysis", "trainer", "client", "worker", "orchestrator", "cli", "sim"}) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(SourcePath(dir), ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string ext = it->path().extension().string();
      if (ext != ".cc" && ext != ".h") {
        continue;
      }
      std::ifstream in(it->path());
      std::stringstream text;
      text << in.rdbuf();
      const std::string s = text.str();
      for (std::sregex_iterator m(s.begin(), s.end(), site), end; m != end; ++m) {
        names.insert((*m)[1].str());
      }
    }
  }
  return {names.begin(), names.end()};
}

enum class Mode { kUpload, kShared };
const char* Name(Mode m) { return m == Mode::kUpload ? "upload" : "shared"; }

// The batch: four matches that build a dataset, its extraction and training,
// then a pair in which Cyrus2018 marks with the fresh model, under a
// sequential test.
json MatrixSpec() {
  return {{"name", "crash-matrix"},
          // A synch cycle waits for every player however loaded the machine
          // (1.25 s by default, after which a slow team's cycle is lost and the
          // game, its log and its dataset change with the load, not the crash).
          {"server",
           {{"profile", "minisim"},
            {"options", {{"server::half_time", 100}, {"minisim::synch_timeout_ms", 60000}}}}},
          {"seed", 11},
          {"matchups",
           {{{"left", "Helios2017"}, {"right", "Gliders2016"}, {"rounds", 2}, {"swap_sides", true}},
            {{"left", "Cyrus2018"},
             {"right", "Helios2017"},
             {"rounds", 1},
             {"swap_sides", true},
             {"after_training", true},
             {"models", {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "high"}}}}}}}},
          // One unit, so that its decision comes with the batch's last
          // match whatever the order of completions.
          {"sequential",
           {{"test", "head_to_head"},
            {"candidate", "Cyrus2018"},
            {"baseline", "Helios2017"},
            {"elo0", 1500},
            {"elo1", 2000},
            {"alpha", 0.4},
            {"beta", 0.4},
            {"after_training", true}}},
          {"extract", {{"teams", {"Helios2017"}}, {"levels", {"high"}}}},
          {"train",
           {{"teams", {"Helios2017"}},
            {"levels", {"high"}},
            {"hidden", {8}},
            {"epochs", 3},
            {"seed", 5}}}};
}

// What the batch produced, in an order that does not depend on timing (task
// ids do: follow-ups are numbered as matches complete): per match its teams,
// score and outcome; the shards and models, each with its team, level,
// samples and the sha256 of its file; the models' metrics.
json Summary(Cluster& c, int64_t batch) {
  json out = {{"matches", json::array()}, {"shards", json::array()}, {"models", json::array()}};
  const json results = c.Results(batch);
  for (const json& m : results["matches"]) {
    out["matches"].push_back({m["index"], m["left"], m["right"], m.value("left_score", json()),
                              m.value("right_score", json()), m.value("outcome", "")});
  }
  std::sort(out["matches"].begin(), out["matches"].end());
  out["sequential"] = c.Show(batch).value("sequential", json());
  auto store = db::Store::OpenReadOnly(c.dir().File("data/kickoff.db"));
  EXPECT_TRUE(store.ok()) << store.status().ToString();
  if (!store.ok()) {
    return out;
  }
  auto sha_of = [&](int64_t task, const std::string& path) -> std::string {
    auto arts = (*store)->ListArtifacts(task);
    for (const db::ArtifactRow& a : arts.ok() ? *arts : std::vector<db::ArtifactRow>{}) {
      if (a.path == path) {
        return a.sha256;
      }
    }
    return "no artifact " + path;
  };
  auto shards = (*store)->ListShards(std::nullopt, std::nullopt, batch);
  EXPECT_TRUE(shards.ok());
  for (const db::ShardRow& r : shards.ok() ? *shards : std::vector<db::ShardRow>{}) {
    out["shards"].push_back(
        {r.team, Name(r.level), Name(r.sampling), r.samples, sha_of(r.task_id, r.path)});
  }
  std::sort(out["shards"].begin(), out["shards"].end());
  auto models = (*store)->ListModels(std::nullopt);
  EXPECT_TRUE(models.ok());
  for (const db::ModelRow& m : models.ok() ? *models : std::vector<db::ModelRow>{}) {
    if (m.batch_id == batch) {
      out["models"].push_back(
          {m.team, Name(m.level), m.samples, json::parse(m.metrics), sha_of(m.task_id, m.path)});
    }
  }
  return out;
}

struct Played {
  json summary;
  std::set<std::string> reached;  // failpoints the run passed (baseline only)
};

// The batch's state, "" when kickoffd does not answer.
std::string StateOf(Cluster& c, int64_t batch) {
  const json shown = c.Show(batch);
  return shown.is_object() ? shown.value("state", "") : "";
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The failpoints a process's stderr says fired ("failpoint NAME: ACTION").
std::set<std::string> Fired(const std::string& text) {
  static const std::regex line(R"(failpoint ([a-z0-9_.]+): (crash|error|stall))");
  std::set<std::string> out;
  for (std::sregex_iterator m(text.begin(), text.end(), line), end; m != end; ++m) {
    out.insert((*m)[1].str());
  }
  return out;
}

std::string StderrOf(const Cluster& c) {
  std::string all;
  std::error_code ec;
  for (fs::directory_iterator it(c.dir().path(), ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".err") {
      all += ReadAll(it->path().string());
    }
  }
  return all;
}

// The last lines of every process's logs, for a failure's message.
void DumpLogs(const Cluster& c) {
  std::error_code ec;
  for (fs::directory_iterator it(c.dir().path(), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string ext = it->path().extension().string();
    if (ext != ".err" && ext != ".out") {
      continue;
    }
    const std::string text = ReadAll(it->path().string());
    std::cout << "--- " << it->path().filename().string() << " (last 3000 bytes)\n"
              << text.substr(text.size() > 3000 ? text.size() - 3000 : 0) << std::endl;
  }
}

// The invariants on the stored batch and the files (see the top of the file).
void ExpectStoredConsistent(Cluster& c, int64_t batch, const std::string& root,
                            const std::string& where) {
  const json show = c.Show(batch);
  for (const auto& [kind, want] :
       std::map<std::string, int>{{"match", 6}, {"extract", 4}, {"train", 1}}) {
    EXPECT_EQ(show["tasks"][kind].value("done", 0), want) << where << ": " << show.dump();
    for (const auto& [state, n] : show["tasks"][kind].items()) {
      if (state != "done" && state != "total") {
        EXPECT_EQ(n, 0) << where << ": " << kind << " " << state << ": " << show.dump();
      }
    }
  }
  ExpectOneCompletedResultPerMatch(c.Results(batch), 6);
  // Rows against files, through the database itself.
  auto store = db::Store::OpenReadOnly(c.dir().File("data/kickoff.db"));
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto tasks = (*store)->ListTasks(batch, std::nullopt);
  ASSERT_TRUE(tasks.ok()) << tasks.status().ToString();
  std::set<std::string> named_data, named_shared;
  for (const db::TaskRow& t : *tasks) {
    auto arts = (*store)->ListArtifacts(t.id);
    ASSERT_TRUE(arts.ok());
    for (const db::ArtifactRow& a : *arts) {
      const bool shared = a.location == "shared";
      const std::string file = (shared ? root : c.dir().File("data")) + "/" + a.path;
      (shared ? named_shared : named_data).insert(fs::path(file).lexically_normal().string());
      auto d = Sha256File(file);
      ASSERT_TRUE(d.ok()) << where << ": task " << t.id << " artifact " << a.name << ": "
                          << d.status().ToString();
      EXPECT_EQ(d->size, a.size) << where << ": " << file;
      EXPECT_EQ(d->sha256, a.sha256) << where << ": " << file;
    }
  }
  auto unnamed = [&](const std::string& dir, const std::set<std::string>& named,
                     const std::string& skip) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string p = it->path().lexically_normal().string();
      if (!skip.empty() && p.rfind(skip, 0) == 0) {
        EXPECT_FALSE(it->is_regular_file()) << where << ": left in the staging area: " << p;
        continue;
      }
      if (it->is_regular_file() && named.count(p) == 0 &&
          it->path().filename() != ".kickoff-root") {  // the shared root's mark
        ADD_FAILURE() << where << ": a file no row names: " << p;
      }
    }
  };
  unnamed(c.dir().File("data/artifacts"), named_data,
          fs::path(c.dir().File("data/artifacts/staging")).lexically_normal().string());
  if (!root.empty()) {
    unnamed(root, named_shared, "");
  }
}

// Plays the matrix batch; with `failpoint`, its process crashes there once
// and is started again. `arm_all`: every failpoint armed to report when it
// is first reached, without effect (the baseline). Long on purpose: one
// run's steps (arm, start, submit, restart what crashed, check) in order.
Played PlayBatch(Mode mode, const std::string& failpoint, bool arm_all) {
  const std::vector<std::string> names = FailpointsInSources();
  std::string arming;
  if (arm_all) {
    for (const std::string& n : names) {
      arming += (arming.empty() ? "" : ",") + n + "=stall:0";
    }
  } else if (!failpoint.empty()) {
    arming = failpoint + "=crash";
  }
  const bool in_daemon = failpoint.rfind("kickoffd.", 0) == 0;
  ::setenv("KICKOFF_FAILPOINTS", (in_daemon || arm_all) ? arming.c_str() : "", 1);
  TempDir root_dir;
  const std::string root = mode == Mode::kShared ? root_dir.File("root") : "";
  if (!root.empty()) {
    fs::create_directories(root);
  }
  const std::vector<std::string> shared =
      root.empty() ? std::vector<std::string>{} : std::vector<std::string>{"--artifact-root", root};
  // 5 s leases: a crash that loses a lease costs one expiry, and a loaded
  // machine (two of these at once on two cores) must not expire live ones.
  Cluster c(5, {}, "127.0.0.1", shared);
  ::unsetenv("KICKOFF_FAILPOINTS");
  const std::string where = failpoint.empty() ? std::string("baseline ") + Name(mode)
                                              : failpoint + " (" + Name(mode) + ")";
  bool crashed = false;
  auto restart_daemon_if_dead = [&] {
    if (!c.daemon().Running()) {
      EXPECT_TRUE(Fired(StderrOf(c)).count(failpoint)) << where << ": kickoffd died elsewhere";
      crashed = true;
      c.SetEnv({{"KICKOFF_FAILPOINTS", ""}});
      c.RestartDaemon();
    }
  };
  if (!c.DaemonListening()) {  // it crashed starting (a migration)
    restart_daemon_if_dead();
  }
  EXPECT_TRUE(c.DaemonListening()) << where;
  if (!c.DaemonListening()) {
    DumpLogs(c);
    return {};
  }
  int64_t batch = 0;
  for (int tries = 0; tries < 2 && batch == 0; ++tries) {
    auto r = c.Api().Call("POST", "/v1/batches", [&] {
      cli::SubmitFlags f{"", SourcePath("configs/teams/minisim.json"),
                         SourcePath("configs/servers/minisim.json"), ""};
      const std::string spec = c.dir().Write("spec.json", MatrixSpec().dump());
      f.spec = spec;
      return *cli::BuildSubmitBody(f);
    }());
    if (r.ok()) {
      batch = (*r)["id"].get<int64_t>();
      break;
    }
    c.daemon().Wait(10s);
    restart_daemon_if_dead();
    const json listed = c.Get("/v1/batches");
    for (const json& b : listed.value("batches", json::array())) {
      batch = b["id"].get<int64_t>();  // stored before the crash
    }
  }
  EXPECT_NE(batch, 0) << where;
  if (batch == 0) {
    return {};
  }
  const bool in_worker = failpoint.rfind("worker.", 0) == 0;
  if (in_worker || arm_all) {
    c.SetEnv({{"KICKOFF_FAILPOINTS", arming}});
  }
  Subprocess* worker = &c.StartWorker("w1", 2, "", shared);
  c.SetEnv({{"KICKOFF_FAILPOINTS", ""}});
  const auto deadline = std::chrono::steady_clock::now() + 240s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (StateOf(c, batch) == "finished") {
      break;
    }
    restart_daemon_if_dead();
    if (!worker->Running()) {
      EXPECT_TRUE(in_worker && Fired(StderrOf(c)).count(failpoint))
          << where << ": the worker died elsewhere";
      crashed = true;
      worker = &c.StartWorker("w1", 2, "", shared);
    }
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(StateOf(c, batch), "finished") << where << ": " << c.Show(batch).dump();
  std::cout << where << ": finished after "
            << std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() -
                                                                deadline + 240s)
                   .count()
            << " s" << std::endl;
  Played run;
  run.summary = Summary(c, batch);
  run.reached = Fired(StderrOf(c));
  if (!failpoint.empty() && !crashed) {
    return run;  // not reached in this mode: the caller skips
  }
  // A clean restart cleans the staging area; then the files must match the rows.
  c.KillDaemon();
  c.RestartDaemon();
  ExpectStoredConsistent(c, batch, root, where);
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().path()), 0) << where << ": processes left";
  if (::testing::Test::HasFailure()) {
    DumpLogs(c);
  }
  return run;
}

// The baseline of a mode, played once per build and kept under the build
// directory (the matrix's tests run in parallel processes: a lock orders them).
Played Baseline(Mode mode) {
  const std::string path = std::string(KICKOFF_BINARY_DIR) + "/crash-matrix-baseline-" +
                           Name(mode) + "-" + Sha256Hex(MatrixSpec().dump()).substr(0, 12) +
                           ".json";
  const int fd = ::open((path + ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  ::flock(fd, LOCK_EX);
  Played run;
  std::error_code ec;
  const auto built = fs::last_write_time(BinaryPath("kickoffd"), ec);
  if (fs::exists(path) && fs::last_write_time(path, ec) > built) {
    const json j = json::parse(ReadAll(path));
    run.summary = j["summary"];
    for (const json& n : j["reached"]) {
      run.reached.insert(n.get<std::string>());
    }
  } else {
    run = PlayBatch(mode, "", true);
    std::ofstream(path + ".tmp") << json{{"summary", run.summary}, {"reached", run.reached}}.dump();
    fs::rename(path + ".tmp", path, ec);
  }
  ::flock(fd, LOCK_UN);
  ::close(fd);
  return run;
}

class CrashMatrixTest : public ::testing::TestWithParam<std::tuple<std::string, Mode>> {};

void PrintTo(Mode m, std::ostream* out) { *out << Name(m); }

TEST_P(CrashMatrixTest, RecoversWithEveryInvariant) {
  const auto& [failpoint, mode] = GetParam();
  if (!failpoint::Armable()) {
    GTEST_SKIP() << "failpoints are not armable in this build (-DKICKOFF_FAILPOINTS=OFF)";
  }
  const Played base = Baseline(mode);
  ASSERT_FALSE(base.summary.is_null());
  if (base.reached.count(failpoint) == 0) {
    GTEST_SKIP() << failpoint << " is not reached with " << Name(mode) << " artifacts";
  }
  const Played run = PlayBatch(mode, failpoint, false);
  ASSERT_TRUE(run.reached.count(failpoint)) << failpoint << ": did not fire";
  EXPECT_EQ(run.summary, base.summary) << failpoint << " (" << Name(mode) << ")";
}

std::string ParamName(const ::testing::TestParamInfo<CrashMatrixTest::ParamType>& info) {
  std::string n = std::get<0>(info.param) + "_" + Name(std::get<1>(info.param));
  std::replace(n.begin(), n.end(), '.', '_');
  return n;
}

INSTANTIATE_TEST_SUITE_P(Failpoints, CrashMatrixTest,
                         ::testing::Combine(::testing::ValuesIn(FailpointsInSources()),
                                            ::testing::Values(Mode::kUpload, Mode::kShared)),
                         ParamName);

TEST(CrashMatrix, EveryFailpointIsReached) {
  if (!failpoint::Armable()) {
    GTEST_SKIP() << "failpoints are not armable in this build (-DKICKOFF_FAILPOINTS=OFF)";
  }
  const std::vector<std::string> names = FailpointsInSources();
  ASSERT_GE(names.size(), 20u);
  const Played up = Baseline(Mode::kUpload), sh = Baseline(Mode::kShared);
  int runs = 0;
  for (const std::string& n : names) {
    const int modes = static_cast<int>(up.reached.count(n) + sh.reached.count(n));
    EXPECT_GT(modes, 0) << n << " is reached by no run of the matrix";
    runs += modes;
  }
  std::cout << "crash matrix: " << names.size() << " failpoints, " << runs
            << " crash runs (failpoint x artifact mode reached)" << std::endl;
}

// What a power cut leaves is the files as they are on disk: kickoffd stalls
// just after a completion's commit (before it answers), the test copies the
// database with its WAL then, and the copy has the completion and its
// artifact rows. The copy reads through the page cache, so it shows that
// the files alone hold the commit, not that they are on the disk: that is
// synchronous = FULL (db/database.h), checked by MigratorTest.
TEST(CrashMatrix, ACopyOfTheFilesTakenAtTheCommitHasTheCompletion) {
  if (!failpoint::Armable()) {
    GTEST_SKIP() << "failpoints are not armable in this build (-DKICKOFF_FAILPOINTS=OFF)";
  }
  ::setenv("KICKOFF_FAILPOINTS", "kickoffd.complete.committed=stall:4000", 1);
  Cluster c(30);
  ::unsetenv("KICKOFF_FAILPOINTS");
  const int64_t batch = c.Submit(1, 100, json::object(), 1);  // 2 short matches
  c.StartWorker("w1", 1);
  ASSERT_TRUE(
      WaitFor([&] { return Fired(ReadAll(c.dir().File("kickoffd.err"))).size() == 1; }, 120s));
  const std::string copy = c.dir().File("copy");
  fs::create_directories(copy);
  for (const char* f : {"kickoff.db", "kickoff.db-wal", "kickoff.db-shm"}) {
    std::error_code ec;
    fs::copy_file(c.dir().File(std::string("data/") + f), copy + "/" + f, ec);
  }
  auto store = db::Store::OpenReadOnly(copy + "/kickoff.db");
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto tasks = (*store)->ListTasks(batch, TaskKind::kMatch);
  ASSERT_TRUE(tasks.ok());
  int done = 0;
  for (const db::TaskRow& t : *tasks) {
    if (t.state != TaskState::kDone) {
      continue;
    }
    ++done;
    EXPECT_TRUE(t.completed_attempt.has_value());
    auto arts = (*store)->ListArtifacts(t.id);
    ASSERT_TRUE(arts.ok());
    EXPECT_FALSE(arts->empty());
  }
  EXPECT_EQ(done, 1);  // the one whose answer is held
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
}

}  // namespace
}  // namespace kickoff::testing
