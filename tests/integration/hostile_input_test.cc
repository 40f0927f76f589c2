// Dirty and hostile input against a real kickoffd on loopback (issue 19):
// each fault that once crashed, stalled or corrupted, with its input, and
// the good behaviour asserted: a clear 4xx, kickoffd still answering
// /v1/health afterwards (and after a restart where the input was stored),
// bounded memory and CPU where those were the fault.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "client/api_client.h"
#include "tests/support/daemon.h"
#include "tests/support/subprocess.h"
#include "tests/support/tcp_proxy.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

// A field of /proc/PID/status in kB (VmRSS, VmHWM), -1 when unreadable.
int64_t StatusKb(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) {
      return std::stoll(line.substr(field.size() + 1));
    }
  }
  return -1;
}

// User plus system CPU seconds of a process, from /proc/PID/stat.
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream rest(all.substr(all.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14 || i == 15) {
      ticks += std::stod(field);
    }
  }
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

class HostileInputTest : public ::testing::Test {
 protected:
  HostileInputTest() : daemon_(dir_.File("data")), api_(daemon_.Endpoint()) {}

  // Submits a one-round demo batch and leases one match: {id, attempt_id}.
  std::pair<std::string, std::string> LeaseOne() {
    EXPECT_TRUE(api_.Call("POST", "/v1/batches", DemoBody(1)).ok());
    auto lease =
        api_.Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
    EXPECT_TRUE(lease.ok());
    const json t = (*lease)["tasks"][0];
    return {std::to_string(t["id"].get<int64_t>()), t["attempt_id"].get<std::string>()};
  }
  bool Healthy() {
    client::ApiClient anonymous(daemon_.Endpoint(false));
    auto h = anonymous.Raw("GET", "/v1/health", "", false);
    return h.ok() && h->status == 200;
  }

  TempDir dir_;
  Daemon daemon_;
  client::ApiClient api_;
};

TEST_F(HostileInputTest, AnOutcomeThatIsNotOneIsA400AndTheTaskStaysLeased) {
  auto [tid, attempt] = LeaseOne();
  for (const json& outcome : {json(5), json(nullptr), json("exploded")}) {
    json body = {{"attempt_id", attempt}, {"success", true}, {"result", {{"outcome", outcome}}}};
    auto r = api_.Raw("POST", "/v1/tasks/" + tid + "/complete", body.dump());
    ASSERT_TRUE(r.ok()) << outcome.dump() << ": "
                        << r.status().ToString();  // not a dropped connection
    EXPECT_EQ(r->status, 400) << r->body;
    EXPECT_THAT(r->body, HasSubstr("/result/outcome")) << r->body;
  }
  EXPECT_TRUE(
      api_.Call("POST", "/v1/tasks/" + tid + "/heartbeat", json{{"attempt_id", attempt}}).ok());
  auto ok = api_.Call(
      "POST", "/v1/tasks/" + tid + "/complete",
      json{{"attempt_id", attempt},
           {"success", true},
           {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}}});
  EXPECT_TRUE(ok.ok()) << ok.status().ToString();
}

TEST_F(HostileInputTest, NestingPastTheLimitIsRefusedAtTheDoorAndStoredResultsStayReadable) {
  auto [tid, attempt] = LeaseOne();
  const int depth = 60'000;  // about 120 KB; stored once, it crashed every read of the results
  const std::string deep = std::string(depth, '[') + std::string(depth, ']');
  const std::string body =
      R"({"attempt_id": ")" + attempt +
      R"(", "success": true, "result": {"outcome": "completed", "validity": {"x": )" + deep + "}}}";
  auto r = api_.Raw("POST", "/v1/tasks/" + tid + "/complete", body);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(r->body, HasSubstr("/result/validity/x/0/0"));
  EXPECT_THAT(r->body, HasSubstr("nested deeper than 64 levels"));
  // Nesting within the limit is stored and read back, before and after a restart.
  const std::string ok_deep = std::string(50, '[') + std::string(50, ']');
  auto stored =
      api_.Raw("POST", "/v1/tasks/" + tid + "/complete",
               R"({"attempt_id": ")" + attempt +
                   R"(", "success": true, "result": {"outcome": "completed", "left_score": 0, )"
                   R"("right_score": 0, "validity": {"x": )" +
                   ok_deep + "}}}");
  ASSERT_EQ(stored->status, 200) << stored->body;
  auto results = api_.Call("GET", "/v1/batches/1/results");
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  daemon_.proc().Signal(SIGTERM);
  ASSERT_TRUE(daemon_.proc().Wait(10s).has_value());
  Daemon again(dir_.File("data"), 60);
  client::ApiClient api(again.Endpoint());
  EXPECT_TRUE(api.Call("GET", "/v1/batches/1/results").ok());
  EXPECT_TRUE(api.Call("GET", "/v1/health").ok());
}

TEST_F(HostileInputTest, DeepBodiesWithoutATokenCostLittleAndAreNotParsedWhereNoBodyIsTaken) {
  const pid_t pid = daemon_.proc().pid();
  const int64_t before = StatusKb(pid, "VmRSS");
  client::ApiClient anonymous(daemon_.Endpoint(false));
  const std::string deep((1 << 20) - 16, '[');  // just under the 1 MiB body limit
  const auto start = std::chrono::steady_clock::now();
  // GET takes no body: refused unread, as the old parse took 1.9 GB for 40,000 levels.
  auto get = anonymous.Raw("GET", "/v1/health", deep, false);
  ASSERT_TRUE(get.ok()) << get.status().ToString();
  EXPECT_EQ(get->status, 400);
  EXPECT_THAT(get->body, HasSubstr("GET requests take no body"));
  // A POST without a token is refused before its body is read.
  auto post = anonymous.Raw("POST", "/v1/lease", deep, false);
  ASSERT_TRUE(post.ok()) << post.status().ToString();
  EXPECT_EQ(post->status, 401);
  // With the token the depth limit stops the parse at level 65.
  auto with_token = api_.Raw("POST", "/v1/lease", deep);
  ASSERT_TRUE(with_token.ok());
  EXPECT_EQ(with_token->status, 400);
  EXPECT_THAT(with_token->body, HasSubstr("nested deeper than 64 levels"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 10.0);  // generous for a loaded machine; it was 8 s for 80 KB alone
  const int64_t peak = StatusKb(pid, "VmHWM");
  EXPECT_LT(peak - before, 64 * 1024)
      << "kickoffd's peak RSS grew from " << before << " kB to " << peak << " kB";
  EXPECT_TRUE(Healthy());
}

TEST_F(HostileInputTest, BytesThatAreNotUtf8AnywhereGetAnAnswer) {
  auto [tid, attempt] = LeaseOne();
  // A raw 0xFF inside a JSON string, and one in an error detail quoted back.
  auto raw = api_.Raw("POST", "/v1/tasks/" + tid + "/complete",
                      "{\"attempt_id\": \"" + attempt + "\xff\", \"success\": false}");
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  EXPECT_EQ(raw->status, 400);
  EXPECT_TRUE(json::accept(raw->body)) << raw->body;
  auto quoted = api_.Raw("POST", "/v1/lease",
                         "{\"worker\": \"w\", \"kinds\": [\"m\\u00e9\xe9\"], \"slots\": 1}");
  ASSERT_TRUE(quoted.ok());
  EXPECT_EQ(quoted->status, 400);
  EXPECT_TRUE(json::accept(quoted->body)) << quoted->body;
  auto query = api_.Raw("GET", "/v1/datasets?batch=%FF");
  ASSERT_TRUE(query.ok());
  EXPECT_EQ(query->status, 400);
  EXPECT_TRUE(json::accept(query->body)) << query->body;
  client::ApiClient anonymous(daemon_.Endpoint(false));
  auto nothing = anonymous.Raw("GET", "/v1/%FF%FE", "", false);
  ASSERT_TRUE(nothing.ok());
  EXPECT_EQ(nothing->status, 401);
  EXPECT_TRUE(Healthy());
}

TEST_F(HostileInputTest, AnArtifactNeverUploadedIsNamedWithoutTheServersPaths) {
  auto [tid, attempt] = LeaseOne();
  auto r =
      api_.Raw("POST", "/v1/tasks/" + tid + "/complete",
               json{{"attempt_id", attempt},
                    {"success", true},
                    {"artifacts", {"game.rcg.gz"}},
                    {"result", {{"outcome", "completed"}, {"left_score", 0}, {"right_score", 0}}}}
                   .dump());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, 400);
  EXPECT_THAT(r->body,
              HasSubstr("/artifacts/0: \\\"game.rcg.gz\\\" was not uploaded by this attempt"));
  EXPECT_THAT(r->body, Not(HasSubstr(dir_.path())));
  EXPECT_TRUE(
      api_.Call("POST", "/v1/tasks/" + tid + "/heartbeat", json{{"attempt_id", attempt}}).ok());
  // "No route" names what was asked for.
  auto none = api_.Raw("GET", "/v1/nothing/here?x=1");
  EXPECT_EQ(none->status, 404);
  EXPECT_THAT(none->body, HasSubstr("no route GET /v1/nothing/here?x=1"));
}

TEST_F(HostileInputTest, SharedArtifactsThatCannotBeTakenAreA400NamingWhereAndTheTaskStays) {
  auto [tid, attempt] = LeaseOne();
  const json ok = {{"name", "game.rcg.gz"},
                   {"path", "b1/t" + tid + "/" + attempt + "/game.rcg.gz"},
                   {"size", 3},
                   {"sha256", std::string(64, 'a')}};
  json many = json::array();
  for (int i = 0; i < 257; ++i) {
    json a = ok;
    a["name"] = "n" + std::to_string(i);
    many.push_back(a);
  }
  json long_path = ok;
  long_path["path"] = std::string(5000, '/');
  json bad_sha = ok;
  bad_sha["sha256"] = "zz";
  const std::pair<json, std::string> cases[] = {
      {json::array({ok}), "/shared_artifacts: this kickoffd runs without --artifact-root"},
      {many, "/shared_artifacts: must be an array of at most 256 artifacts"},
      {json::array({long_path}), "/shared_artifacts/0/path: must be 1 to 1024 bytes"},
      {json::array({bad_sha}), "/shared_artifacts/0/sha256: must be 64 lowercase hex digits"},
      {json("b1/t1/a/n"), "/shared_artifacts: must be an array"},
  };
  for (const auto& [shared, why] : cases) {
    const json body = {{"attempt_id", attempt}, {"success", true}, {"shared_artifacts", shared}};
    auto r = api_.Raw("POST", "/v1/tasks/" + tid + "/complete", body.dump());
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(r->status, 400) << r->body;
    EXPECT_THAT(r->body, HasSubstr(why));
  }
  EXPECT_TRUE(
      api_.Call("POST", "/v1/tasks/" + tid + "/heartbeat", json{{"attempt_id", attempt}}).ok());
}

TEST_F(HostileInputTest, LeaseKindsOfEveryLengthDoNotGrowTheStatementCache) {
  const pid_t pid = daemon_.proc().pid();
  ASSERT_TRUE(api_.Call("GET", "/v1/health").ok());
  const int64_t before = StatusKb(pid, "VmRSS");
  json kinds = json::array();
  for (int n = 1; n <= 1500; ++n) {
    kinds.push_back(n % 3 == 0 ? "train" : n % 3 == 1 ? "match" : "extract");
    auto r = api_.Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", kinds}, {"slots", 1}});
    ASSERT_TRUE(r.ok()) << n << ": " << r.status().ToString();
  }
  const int64_t after = StatusKb(pid, "VmRSS");
  // One statement per length took 3,000 lengths from 8 MB to 773 MB.
  EXPECT_LT(after - before, 32 * 1024)
      << "kickoffd's RSS grew from " << before << " kB to " << after << " kB";
}

TEST_F(HostileInputTest, AWorkerHeartbeatAtItsLimitIsAnsweredAndPastItRefused) {
  json leases = json::array();
  for (int task = 1; task <= 4096; ++task) {
    leases.push_back({{"task", task}, {"attempt_id", std::string(64, 'a')}});
  }
  auto r = api_.Call("POST", "/v1/heartbeat", json{{"worker", "w"}, {"leases", leases}});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE((*r)["renewed"].empty());
  ASSERT_EQ((*r)["refused"].size(), 4096u);
  EXPECT_EQ((*r)["refused"][4095]["error"], "not_found");
  leases.push_back({{"task", 4097}, {"attempt_id", "a"}});
  auto past = api_.Call("POST", "/v1/heartbeat", json{{"worker", "w"}, {"leases", leases}});
  EXPECT_EQ(past.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(past.status().message(), HasSubstr("/leases: must have at most 4096 elements"));
  EXPECT_TRUE(Healthy());
}

TEST_F(HostileInputTest, AFaultOfKickoffdIsA500WithAnErrorIdItsLogAlsoHas) {
  ASSERT_TRUE(api_.Call("POST", "/v1/batches", DemoBody(1)).ok());
  // A stored payload that is not JSON: kickoffd wrote every payload itself, so
  // reading one back is not checked, and a fault there is kickoffd's own.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(dir_.File("data/kickoff.db").c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 5000);
  ASSERT_EQ(
      sqlite3_exec(db, "UPDATE tasks SET payload = '{' WHERE id = 1", nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(db);
  auto r = api_.Raw("POST", "/v1/lease",
                    json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}}.dump());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->status, 500) << r->body;
  const json reply = json::parse(r->body);
  const std::string id = reply["error_id"];
  EXPECT_THAT(reply["detail"].get<std::string>(), HasSubstr(id));
  EXPECT_TRUE(WaitFor([&] { return daemon_.log().find("error " + id) != std::string::npos; }, 5s))
      << daemon_.log();
  // The same client (its connection) goes on.
  EXPECT_TRUE(api_.Call("GET", "/v1/batches").ok());
  EXPECT_TRUE(Healthy());
}

TEST(HostileFilesTest, TokenFilesOthersCanReadAndShortTokensAreRefused) {
  TempDir dir;
  const std::string open_file = dir.Write("open-token", std::string(40, 'k') + "\n");
  ::chmod(open_file.c_str(), 0644);
  CommandOutput o = RunCommand({BinaryPath("kickoffd"), "--data", dir.File("d1"), "--listen",
                                "127.0.0.1:0", "--token-file", open_file});
  EXPECT_EQ(o.code, 2);
  EXPECT_THAT(o.err, HasSubstr("can be read by others (mode 0644)"));
  EXPECT_THAT(o.err, HasSubstr("chmod 600 " + open_file));
  const std::string short_file = dir.Write("short-token", "x\n");
  ::chmod(short_file.c_str(), 0600);
  o = RunCommand({BinaryPath("kickoffd"), "--data", dir.File("d2"), "--listen", "127.0.0.1:0",
                  "--token-file", short_file});
  EXPECT_EQ(o.code, 2);
  EXPECT_THAT(o.err, HasSubstr("the token is 1 bytes, fewer than 16"));
}

TEST(HostileFilesTest, ASecondCoordinatorOnOneDataDirectoryExitsTwoNamingTheFirst) {
  TempDir dir;
  Daemon first(dir.File("data"));
  ASSERT_TRUE(first.proc().Running());
  const std::string addr = ReadFile(dir.File("data/kickoffd.addr"));
  CommandOutput second =
      RunCommand({BinaryPath("kickoffd"), "--data", dir.File("data"), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(second.code, 2);
  EXPECT_THAT(second.err, HasSubstr("in use by another coordinator (pid " +
                                    std::to_string(first.proc().pid())));
  // The first one's address file is its own still.
  EXPECT_EQ(ReadFile(dir.File("data/kickoffd.addr")), addr);
  // So does kickoff run, whose coordinator is embedded.
  CommandOutput run =
      RunCommand({BinaryPath("kickoff"), "run", SourcePath("configs/matchups/demo.json"), "--teams",
                  SourcePath("configs/teams/minisim.json"), "--data", dir.File("data")});
  EXPECT_EQ(run.code, 2) << run.err;
  EXPECT_THAT(run.err, HasSubstr("in use by another coordinator"));
  // The database and the artifacts are the owner's alone.
  struct stat st {};
  ASSERT_EQ(::stat(dir.File("data/kickoff.db").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat(dir.File("data/artifacts").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
}

TEST(HostileFilesTest, OutOfDescriptorsTheAcceptLoopWaitsInsteadOfSpinning) {
  TempDir dir;
  Daemon daemon(dir.File("data"), 60, {FindProgram("prlimit"), "--nofile=40:40"});
  ASSERT_TRUE(daemon.proc().Running()) << ReadFile(dir.File("data.err"));
  const int port = daemon.Endpoint().port;
  std::vector<int> fds;
  for (int i = 0; i < 60; ++i) {  // more than its descriptors: accept fails with EMFILE
    const int fd = ConnectLoopback(port);
    if (fd >= 0) {
      fds.push_back(fd);
    }
  }
  std::this_thread::sleep_for(500ms);
  const pid_t pid = daemon.proc().pid();
  const double cpu0 = CpuSeconds(pid);
  std::this_thread::sleep_for(2s);
  const double used = CpuSeconds(pid) - cpu0;
  EXPECT_LT(used, 0.5) << "kickoffd used " << used
                       << " CPU-s in 2 s with its descriptors exhausted";
  for (int fd : fds) {
    ::close(fd);
  }
  client::ApiClient anonymous(daemon.Endpoint(false));
  EXPECT_TRUE(WaitFor(
      [&] {
        auto h = anonymous.Raw("GET", "/v1/health", "", false);
        return h.ok() && h->status == 200;
      },
      10s));
  EXPECT_THAT(daemon.log(), HasSubstr("accept failed"));
}

}  // namespace
}  // namespace kickoff::testing
