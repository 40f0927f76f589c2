// The real stack (ctest label `real`): rcssserver 19 and helios-base from the
// prefix in KICKOFF_RCSS_PREFIX (../shared/rcss/build.sh PREFIX; .ci/run
// prepares it), through kickoffd, kickoff-worker and `kickoff run`, with the
// shipped configs/servers/rcssserver19.json and configs/teams/rcss-prefix.json.
// Matches are short (the halves cut through server::half_time). Each test
// skips, saying why, when the variable is unset.
#include "tests/support/real_stack.h"

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "analysis/dataset_writer.h"
#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

#define SKIP_WITHOUT_REAL_STACK()                                                           \
  if (RealPrefix().empty()) {                                                               \
    GTEST_SKIP() << "KICKOFF_RCSS_PREFIX is not set: the real-stack tests need rcssserver " \
                    "19 and helios-base installed there (../shared/rcss/build.sh PREFIX)";  \
  }

std::string Teams() { return SourcePath("configs/teams/rcss-prefix.json"); }
std::string Server() { return SourcePath("configs/servers/rcssserver19.json"); }

// helios-base against itself, `rounds` matches of 2 x half_time seconds.
json ShortBatch(const std::string& name, int half_time, int rounds = 1) {
  return {
      {"name", name},
      {"server", {{"profile", "rcssserver19"}, {"options", {{"server::half_time", half_time}}}}},
      {"matchups",
       json::array(
           {{{"left", "HeliosBase"}, {"right", "HeliosBaseOpponent"}, {"rounds", rounds}}})},
      {"limits", {{"attempts", 1}, {"stall_seconds", 30}}}};
}

// The processes of the matches run from dir (they all carry RCSS_CONF_DIR
// there, the players too) whose executable is comm and whose command line
// holds arg.
std::vector<pid_t> MatchProcessesNamed(const std::string& dir, const std::string& comm,
                                       const std::string& arg) {
  std::vector<pid_t> out;
  for (pid_t pid : Cluster::MatchPidsUnder(dir)) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/comm");
    std::string name;
    std::getline(in, name);
    std::ifstream cmd("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
    const std::string cmdline((std::istreambuf_iterator<char>(cmd)),
                              std::istreambuf_iterator<char>());
    if (name == comm && cmdline.find(arg) != std::string::npos) {
      out.push_back(pid);
    }
  }
  return out;
}

std::string Gunzip(const std::string& path, size_t max) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) {
    return "";
  }
  std::string s(max, '\0');
  const int n = gzread(f, s.data(), static_cast<unsigned>(max));
  gzclose(f);
  s.resize(n > 0 ? static_cast<size_t>(n) : 0);
  return s;
}

// The running game log of the worker's match under dir, "" before there is one.
std::string RunningLog(const std::string& dir) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->path().filename() == "incomplete.rcg") {
      return it->path().string();
    }
  }
  return "";
}

TEST(RealStackTest, AShortMatchOfTwoHeliosBaseTeamsCompletesThroughTheWorker) {
  SKIP_WITHOUT_REAL_STACK();
  Cluster c(30);
  const int64_t batch = c.SubmitWith(ShortBatch("real-short", 50), Teams(), Server());
  c.StartWorker("real", 1);
  ASSERT_TRUE(c.WaitFinished(batch, 150s)) << c.Show(batch).dump();
  const json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 1u);
  const json& m = results["matches"][0];
  ASSERT_EQ(m.value("outcome", ""), "completed") << m.dump(2);
  EXPECT_TRUE(m["left_score"].is_number() && m["right_score"].is_number()) << m.dump();
  // The score of the game log's team records is the CSVSaver line's.
  EXPECT_EQ(m["validity"]["csv_agrees"], true) << m["validity"].dump();
  EXPECT_EQ(m["validity"]["time_over"], true);
  EXPECT_EQ(m["validity"]["present_at_end"], json::array({11, 11}));
  EXPECT_THAT(m["provenance"]["server_version"].get<std::string>(), HasSubstr("19.0.0"));

  // The v6 game log is kept, and extraction finds passes in it.
  const std::string log = c.dir().File("game.rcg.gz");
  ASSERT_TRUE(
      c.Download("/v1/tasks/" + std::to_string(m["task"].get<int64_t>()) + "/artifacts/game.rcg.gz",
                 log)
          .ok());
  EXPECT_EQ(Gunzip(log, 4), "ULG6");
  analysis::ExtractOptions o;
  o.out_dir = c.dir().File("shards");
  o.levels = {FeatureLevel::kLow};
  Result<analysis::ExtractResult> x = analysis::ExtractLog(log, o);
  ASSERT_TRUE(x.ok()) << x.status().ToString();
  EXPECT_EQ(x->left, "HELIOS_BASE");
  EXPECT_EQ(x->right, "HELIOS_OPP");
  int64_t samples = 0;
  for (const auto& s : x->shards) {
    samples += s.samples;
  }
  EXPECT_GT(samples, 0) << "no pass in " << x->stats.shows << " shows";

  // Nothing of the match is left: server, 22 players and 2 coaches.
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(RealStackTest, APlayerKilledMidMatchMakesItInvalidWithItsEvidence) {
  SKIP_WITHOUT_REAL_STACK();
  Cluster c(30);
  const int64_t batch = c.SubmitWith(ShortBatch("real-killed", 80), Teams(), Server());
  c.StartWorker("real", 1);
  // Once the match has played a while, one field player of the left team goes.
  ASSERT_TRUE(WaitFor(
      [&] {
        const std::string rcg = RunningLog(c.dir().File("work"));
        std::error_code ec;
        return !rcg.empty() && fs::file_size(rcg, ec) > 2'000'000;  // a few hundred cycles
      },
      90s));
  const std::vector<pid_t> players =
      MatchProcessesNamed(c.dir().File("work"), "sample_player", "HELIOS_BASE");
  ASSERT_EQ(players.size(), 11u);
  ASSERT_EQ(::kill(*std::max_element(players.begin(), players.end()), SIGKILL), 0);
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  const json m = c.Results(batch)["matches"][0];
  // The server's own account of the disconnection, for a failure's message.
  const std::string server_out = c.dir().File("server.stdout");
  const std::string task = std::to_string(m["task"].get<int64_t>());
  ASSERT_TRUE(c.Download("/v1/tasks/" + task + "/artifacts/server.stdout", server_out).ok());
  EXPECT_EQ(m.value("outcome", ""), "invalid") << m.dump(2) << ReadFile(server_out);
  EXPECT_THAT(ReadFile(server_out), HasSubstr("A player disconnected : (HELIOS_BASE "));
  EXPECT_EQ(m.value("detail", ""), "players present at kick-off 11+11, at the end 10+11");
  EXPECT_EQ(m["validity"]["present_at_end"], json::array({10, 11}));
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(RealStackTest, ATeamWhoseWorkingDirectoryIsMissingFailsWithItsReasonInTheText) {
  SKIP_WITHOUT_REAL_STACK();
  TempDir dir;
  json reg = json::parse(ReadFile(Teams()));
  reg["teams"][1]["working_dir"] = dir.File("no-such-team");
  const std::string teams = dir.Write("teams.json", reg.dump());
  const std::string spec =
      dir.Write("matchups/missing.json", ShortBatch("real-missing", 20).dump());

  // kickoff run checks it here before playing: exit 2, file and pointer.
  CommandOutput run = RunCommand({BinaryPath("kickoff"), "run", spec, "--teams", teams, "--server",
                                  Server(), "--workers", "1", "--data", dir.File("data")},
                                 {}, 60s);
  EXPECT_EQ(run.code, 2) << run.out << run.err;
  EXPECT_THAT(run.err, HasSubstr(teams + ": /teams/1/working_dir: " + dir.File("no-such-team") +
                                 " is not a directory here"));

  // Submitted (a warning: the workers may be elsewhere), the worker fails it
  // as team_failed and watch says why.
  Cluster c(30);
  const std::map<std::string, std::string> env = {{"KICKOFF_URL", c.url()},
                                                  {"KICKOFF_TOKEN_FILE", c.token_file()}};
  CommandOutput submit = RunCommand(
      {BinaryPath("kickoff"), "submit", spec, "--teams", teams, "--server", Server()}, env);
  ASSERT_EQ(submit.code, 0) << submit.out << submit.err;
  EXPECT_THAT(submit.err, HasSubstr("warning: " + teams + ": /teams/1/working_dir"));
  c.StartWorker("real", 1);
  CommandOutput watch = RunCommand({BinaryPath("kickoff"), "watch", "1"}, env, 90s);
  EXPECT_EQ(watch.code, 1) << watch.out << watch.err;
  EXPECT_THAT(watch.out,
              HasSubstr("0 of 1 matches completed\noutcomes: 1 team_failed\n"
                        "  team_failed (1 match): right team HeliosBaseOpponent: its working "
                        "directory " +
                        dir.File("no-such-team") + " does not exist on this worker\n"));
  CommandOutput results = RunCommand({BinaryPath("kickoff"), "results", "1"}, env);
  EXPECT_THAT(results.out, HasSubstr("right team HeliosBaseOpponent: its working directory"));
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(RealStackTest, AServerWhosePortIsTakenAsItStartsIsRetriedOnAnotherBlock) {
  SKIP_WITHOUT_REAL_STACK();
  TempDir dir;
  // The profile's binary holds rcssserver back at its first start until the
  // test has taken its port (the worker's probe has let it go by then).
  const std::string wrapper = dir.Write(
      "rcssserver.sh", "#!/bin/sh\nif [ ! -f " + dir.File("started") + " ]; then\n  touch " +
                           dir.File("started") + "\n  while [ ! -f " + dir.File("go") +
                           " ]; do sleep 0.05; done\nfi\nexec " + RealPrefix() +
                           "/bin/rcssserver \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  json profile = json::parse(ReadFile(Server()));
  profile["binary"] = wrapper;
  const std::string server = dir.Write("rcssserver-held.json", profile.dump());

  Cluster c(30);
  const int64_t batch = c.SubmitWith(ShortBatch("real-port", 20), Teams(), server);
  c.StartWorker("real", 1);
  ASSERT_TRUE(WaitFor([&] { return fs::exists(dir.File("started")); }, 30s));
  const int port = c.port_first();  // the first block the worker tries
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << "port " << port;
  dir.Write("go", "");
  const bool finished = c.WaitFinished(batch, 120s);
  ::close(fd);
  ASSERT_TRUE(finished) << c.Show(batch).dump();
  const json m = c.Results(batch)["matches"][0];
  EXPECT_EQ(m.value("outcome", ""), "completed") << m.dump(2);
  EXPECT_EQ(m["provenance"]["port_retries"], 1) << m["provenance"].dump();
  EXPECT_NE(m["port"], port);
  EXPECT_EQ(m["attempts"], 1);
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(RealStackTest, ARealBatchRunHereGivesOneShardPerMatchAndLevel) {
  SKIP_WITHOUT_REAL_STACK();
  TempDir dir;
  const std::string spec = dir.Write("matchups/four.json", ShortBatch("real-four", 50, 2).dump());
  json s = json::parse(ReadFile(spec));
  s["matchups"][0]["swap_sides"] = true;  // 4 matches
  dir.Write("matchups/four.json", s.dump());
  CommandOutput run =
      RunCommand({BinaryPath("kickoff"), "run", spec, "--teams", Teams(), "--server", Server(),
                  "--workers", "2", "--data", dir.File("data")},
                 {}, 300s);
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("4 of 4 matches completed\noutcomes: 4 completed\n"));
  EXPECT_EQ(Cluster::MatchProcessesUnder(dir.File("data/work")), 0);
  std::vector<std::string> logs;
  for (const auto& e : fs::directory_iterator(dir.File("data/artifacts"))) {
    if (fs::exists(e.path() / "game.rcg.gz")) {
      logs.push_back((e.path() / "game.rcg.gz").string());
    }
  }
  ASSERT_EQ(logs.size(), 4u);
  // The results, read from the data directory in place, name each log file.
  CommandOutput results =
      RunCommand({BinaryPath("kickoff"), "results", "1", "--data", dir.File("data")});
  ASSERT_EQ(results.code, 0) << results.err;
  for (const std::string& log : logs) {
    EXPECT_THAT(results.out, HasSubstr(" " + log + " "));
  }
  std::vector<std::string> argv = {BinaryPath("kickoff"), "extract"};
  argv.insert(argv.end(), logs.begin(), logs.end());
  for (const char* a : {"--team", "HELIOS_BASE", "--out", "shards"}) {
    argv.push_back(a);
  }
  argv.back() = dir.File("shards");
  CommandOutput extract = RunCommand(argv, {}, 120s);
  ASSERT_EQ(extract.code, 0) << extract.out << extract.err;
  std::map<std::string, std::set<std::string>> logs_per_level;  // level -> the log column's values
  for (const auto& e : fs::directory_iterator(dir.File("shards"))) {
    // task<N>.HELIOS_BASE.<level>.csv
    const std::string stem = e.path().stem().string();
    const std::string name = e.path().filename().string();
    const std::string level = stem.substr(stem.rfind('.') + 1);
    std::ifstream in(e.path());
    std::string line;
    std::getline(in, line);  // the header
    std::set<std::string> ids;
    while (std::getline(in, line)) {
      ids.insert(line.substr(0, line.find(',')));
    }
    ASSERT_EQ(ids.size(), 1u) << name;  // one log per shard, named in every row
    logs_per_level[level].insert(*ids.begin());
  }
  for (const char* level : {"low", "mid", "high"}) {
    EXPECT_EQ(logs_per_level[level].size(), 4u) << level;
  }
}

}  // namespace
}  // namespace kickoff::testing
