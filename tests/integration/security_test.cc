// Security: one test for each rule of docs/reliability.md's security section that
// is not already shown elsewhere (token file 0600, 401 without the token and
// 413 on a large body are in kickoffd_test; the refusal to listen beyond
// loopback without a token file too).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "client/api_client.h"
#include "core/sha256.h"
#include "core/team_spec.h"
#include "orchestrator/http_server.h"
#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "worker/process.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

TEST(SecurityTest, TokensAreComparedWholeAndExactly) {
  using kickoff::ConstantTimeEquals;
  const std::string token(64, 'a');
  EXPECT_TRUE(ConstantTimeEquals(token, token));
  EXPECT_FALSE(ConstantTimeEquals(token, token.substr(0, 63)));  // a prefix
  EXPECT_FALSE(ConstantTimeEquals(token, token + "a"));          // an extension
  EXPECT_FALSE(ConstantTimeEquals(token, std::string(63, 'a') + "b"));
  EXPECT_FALSE(ConstantTimeEquals(token, "b" + std::string(63, 'a')));
  EXPECT_FALSE(ConstantTimeEquals(token, ""));
  EXPECT_FALSE(ConstantTimeEquals("", token));
}

TEST(SecurityTest, KickoffdListensOnLoopbackByDefault) {
  TempDir dir;
  Subprocess d({BinaryPath("kickoffd"), "--data", dir.File("data")}, "", dir.File("out"),
               dir.File("err"));
  // Either it listens on 127.0.0.1:7700, or (7700 taken) it says that it could not.
  ASSERT_TRUE(
      WaitFor([&] { return fs::exists(dir.File("data/kickoffd.addr")) || !d.Running(); }, 10s));
  if (fs::exists(dir.File("data/kickoffd.addr"))) {
    EXPECT_EQ(ReadFile(dir.File("data/kickoffd.addr")), "127.0.0.1:7700\n");
    d.Signal(SIGTERM);
    auto st = d.Wait(10s);
    ASSERT_TRUE(st.has_value());
    EXPECT_EQ(st->code, 0);
  } else {
    EXPECT_THAT(ReadFile(dir.File("err")), HasSubstr("127.0.0.1:7700"));
  }
}

TEST(SecurityTest, ArtifactNamesCannotLeaveTheirDirectory) {
  Cluster c(10);
  c.Submit(1, 50, json::object(), 1);
  client::ApiClient api = c.Api();
  auto lease =
      api.Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok());
  const json task = (*lease)["tasks"][0];
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  const std::string content = "evil";
  const std::string file = c.dir().Write("evil", content);
  const std::string query = "?attempt_id=" + client::UrlEncode(task["attempt_id"]) +
                            "&size=4&sha256=" + Sha256Hex(content);
  // As sent on the wire: dot segments, encoded slashes and dots, NUL, hidden names.
  for (const std::string& name :
       std::vector<std::string>{"..", "%2E%2E", "..%2F..%2Fescaped", "a%2Fb", "a%00b", "%00",
                                ".hidden", "%2Fetc%2Fpasswd", "a..b"}) {
    auto r = api.Upload("/v1/tasks/" + tid + "/artifacts/" + name + query, file);
    EXPECT_FALSE(r.ok()) << name;
    if (!r.ok()) {
      EXPECT_NE(r.status().code(), StatusCode::kUnavailable)
          << name << ": " << r.status().ToString();
    }
    // Downloads by such names are refused too.
    EXPECT_FALSE(c.Download("/v1/tasks/" + tid + "/artifacts/" + name, c.dir().File("back")).ok())
        << name;
  }
  // Nothing was written anywhere but under the staging directory.
  for (const auto& e : fs::recursive_directory_iterator(c.dir().path())) {
    EXPECT_EQ(e.path().filename().string().find("escaped"), std::string::npos) << e.path();
    EXPECT_EQ(e.path().filename().string().find("passwd"), std::string::npos) << e.path();
  }
  EXPECT_FALSE(fs::exists(c.dir().File("data/artifacts/staging/" + tid + "/" +
                                       task["attempt_id"].get<std::string>() + "/a..b")));
}

TEST(SecurityTest, TeamNamesCannotLeaveTheirDirectory) {
  // Registry names end up in shard and model file names; rcssserver names in log names.
  for (const std::string& bad :
       std::vector<std::string>{"../x", "a/b", "..", ".hidden", std::string("a\0b", 3)}) {
    json reg = {{"teams", {{{"name", bad}, {"team_name", "X"}, {"argv", {"/bin/true"}}}}}};
    auto r = TeamRegistry::Parse(reg, "reg.json", "/");
    EXPECT_FALSE(r.ok()) << bad;
    json reg2 = {{"teams", {{{"name", "Good"}, {"team_name", bad}, {"argv", {"/bin/true"}}}}}};
    EXPECT_FALSE(TeamRegistry::Parse(reg2, "reg.json", "/").ok()) << bad;
    // The good registry itself parses: the refusals above are the names'.
    json good = {{"teams", {{{"name", "Good"}, {"team_name", "X"}, {"argv", {"/bin/true"}}}}}};
    EXPECT_TRUE(TeamRegistry::Parse(good, "reg.json", "/").ok());
  }
}

TEST(SecurityTest, ArgvIsNeverPassedThroughAShell) {
  TempDir dir;
  worker::PosixLauncher launcher("");
  worker::ProcessSpec spec;
  const std::vector<std::string> args = {"$(touch " + dir.File("a") + ")",
                                         "; touch " + dir.File("b"),
                                         "`touch " + dir.File("c") + "`",
                                         "| touch " + dir.File("d"),
                                         "x y",
                                         "'q'",
                                         "*"};
  spec.argv = {"/bin/echo"};
  spec.argv.insert(spec.argv.end(), args.begin(), args.end());
  spec.cwd = dir.path();
  spec.stdout_path = dir.File("out");
  auto p = launcher.Launch(spec);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  while (!(*p)->Poll()) {
    std::this_thread::sleep_for(10ms);
  }
  std::string expected;
  for (const auto& a : args) {
    expected += (expected.empty() ? "" : " ") + a;
  }
  EXPECT_EQ(ReadFile(dir.File("out")), expected + "\n");  // every argument as given, unexpanded
  for (const char* f : {"a", "b", "c", "d"}) {
    EXPECT_FALSE(fs::exists(dir.File(f))) << f;
  }
}

TEST(SecurityTest, RunDirectoriesAreTheWorkersAlone) {
  Cluster c(10);
  const int64_t batch = c.Submit(1, 300, json::object(), 1);
  c.StartWorker("w", 1);
  ASSERT_TRUE(WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/w")) >= 3; }, 30s));
  int run_dirs = 0;
  for (const auto& e : fs::directory_iterator(c.dir().File("work/w"))) {
    if (e.path().filename().string().rfind("task-", 0) == 0) {
      struct stat st {};
      ASSERT_EQ(::stat(e.path().c_str(), &st), 0);
      EXPECT_EQ(st.st_mode & 0777, 0700u) << e.path();
      ++run_dirs;
    }
  }
  EXPECT_EQ(run_dirs, 1);
  struct stat token {};
  ASSERT_EQ(::stat(c.dir().File("data/token").c_str(), &token), 0);
  EXPECT_EQ(token.st_mode & 0777, 0600u);
  ASSERT_TRUE(c.WaitFinished(batch, 60s));
}

}  // namespace
}  // namespace kickoff::testing
