// kickoffd over real HTTP on loopback with a real SQLite file, driven by the
// project's API client as a minimal worker would.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "cli/api_commands.h"
#include "client/coordinator_api.h"
#include "client/routes.h"
#include "core/sha256.h"
#include "tests/support/daemon.h"
#include "tests/support/subprocess.h"
#include "tests/support/tcp_proxy.h"
#include "tests/support/temp_dir.h"
#include "worker/growing_upload.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

class KickoffdTest : public ::testing::Test {
 protected:
  KickoffdTest() : daemon_(dir_.File("data")), api_(daemon_.Endpoint()) {}
  TempDir dir_;
  Daemon daemon_;
  client::ApiClient api_;
};

TEST_F(KickoffdTest, SubmitListShowCancelRetry) {
  auto r = api_.Call("POST", "/v1/batches", DemoBody());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ((*r)["matches"], 36);
  const int64_t id = (*r)["id"];
  auto list = api_.Call("GET", "/v1/batches?label=test");
  ASSERT_TRUE(list.ok());
  ASSERT_EQ((*list)["batches"].size(), 1u);
  EXPECT_EQ((*list)["batches"][0]["matches"], 36);
  EXPECT_TRUE(api_.Call("GET", "/v1/batches?label=other")->at("batches").empty());
  auto show = api_.Call("GET", "/v1/batches/" + std::to_string(id));
  ASSERT_TRUE(show.ok());
  EXPECT_EQ((*show)["state"], "running");
  EXPECT_EQ((*show)["tasks"]["match"]["queued"], 36);
  // The registry and profile it was validated against are stored with it.
  EXPECT_EQ((*show)["spec"]["name"], "demo");
  auto cancel = api_.Call("POST", "/v1/batches/" + std::to_string(id) + "/cancel", json::object());
  ASSERT_TRUE(cancel.ok());
  EXPECT_EQ((*cancel)["cancelled_tasks"], 36);
  EXPECT_EQ(api_.Call("GET", "/v1/batches/" + std::to_string(id))->at("state"), "cancelled");
  auto retry = api_.Call("POST", "/v1/batches/" + std::to_string(id) + "/retry", json::object());
  EXPECT_EQ(retry.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(api_.Call("GET", "/v1/batches/999").status().code(), StatusCode::kNotFound);
}

TEST_F(KickoffdTest, LeaseHeartbeatUploadCompleteAndStaleAttempts) {
  auto r = api_.Call("POST", "/v1/batches", DemoBody(1));
  ASSERT_TRUE(r.ok());
  const int64_t batch = (*r)["id"];
  auto lease =
      api_.Call("POST", "/v1/lease", json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok());
  ASSERT_EQ((*lease)["tasks"].size(), 1u);
  const json task = (*lease)["tasks"][0];
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  const std::string attempt = task["attempt_id"];
  EXPECT_EQ(task["payload"]["server"]["name"], "minisim");
  EXPECT_TRUE(
      api_.Call("POST", "/v1/tasks/" + tid + "/heartbeat", json{{"attempt_id", attempt}}).ok());

  // Upload: a wrong digest is refused and nothing is kept; the right one is stored.
  std::string content(100000, 'x');
  std::string file = dir_.Write("game.rcg.gz", content);
  std::string sha = Sha256Hex(content);
  std::string base = "/v1/tasks/" + tid +
                     "/artifacts/game.rcg.gz?attempt_id=" + client::UrlEncode(attempt) +
                     "&size=" + std::to_string(content.size());
  auto bad = api_.Upload(base + "&sha256=" + std::string(64, '0'), file);
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("upload does not match"));
  auto too_big = api_.Upload("/v1/tasks/" + tid + "/artifacts/game.rcg.gz?attempt_id=" +
                                 client::UrlEncode(attempt) + "&size=10&sha256=" + sha,
                             file);
  EXPECT_EQ(too_big.status().code(), StatusCode::kResourceExhausted);
  auto escape =
      api_.Upload("/v1/tasks/" + tid + "/artifacts/..?attempt_id=" + client::UrlEncode(attempt) +
                      "&size=" + std::to_string(content.size()) + "&sha256=" + sha,
                  file);
  EXPECT_EQ(escape.status().code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(api_.Upload(base + "&sha256=" + sha, file).ok());

  json done = {{"attempt_id", attempt},
               {"success", true},
               {"result", {{"outcome", "completed"}, {"left_score", 2}, {"right_score", 1}}},
               {"artifacts", {"game.rcg.gz"}}};
  // A stale attempt id: 409, nothing changes.
  json stale = done;
  stale["attempt_id"] = "1-9-deadbeef";
  auto refused = api_.Call("POST", "/v1/tasks/" + tid + "/complete", stale);
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  auto results = api_.Call("GET", "/v1/batches/" + std::to_string(batch) + "/results");
  EXPECT_FALSE(results->at("matches")[0].contains("outcome"));

  auto ok = api_.Call("POST", "/v1/tasks/" + tid + "/complete", done);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ((*ok)["state"], "done");
  // Sent again (the worker never saw the answer): the same answer, stored once.
  auto again = api_.Call("POST", "/v1/tasks/" + tid + "/complete", done);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(*again, *ok);
  results = api_.Call("GET", "/v1/batches/" + std::to_string(batch) + "/results");
  const json& row = results->at("matches")[0];
  EXPECT_EQ(row["outcome"], "completed");
  EXPECT_EQ(row["left_score"], 2);
  ASSERT_EQ(row["artifacts"].size(), 1u);
  EXPECT_EQ(row["artifacts"][0]["sha256"], sha);
  std::string back = dir_.File("back.gz");
  ASSERT_TRUE(api_.Download("/v1/tasks/" + tid + "/artifacts/game.rcg.gz", back).ok());
  EXPECT_EQ(ReadFile(back), content);

  auto metrics = api_.Raw("GET", "/metrics");
  ASSERT_TRUE(metrics.ok());
  EXPECT_THAT(metrics->body, HasSubstr("kickoff_tasks{kind=\"match\",state=\"done\"} 1"));
  EXPECT_THAT(metrics->body, HasSubstr("kickoff_match_results{outcome=\"completed\"} 1"));
}

TEST_F(KickoffdTest, UnrenewedLeaseExpiresAndIsLeasedAgain) {
  ASSERT_TRUE(api_.Call("POST", "/v1/batches", DemoBody(1)).ok());
  auto first =
      api_.Call("POST", "/v1/lease", json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(first.ok());
  const json t1 = (*first)["tasks"][0];
  std::this_thread::sleep_for(3500ms);  // a 2 s lease, reaped every second
  auto second =
      api_.Call("POST", "/v1/lease", json{{"worker", "w2"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(second.ok());
  const json t2 = (*second)["tasks"][0];
  EXPECT_EQ(t2["id"], t1["id"]);
  EXPECT_EQ(t2["attempt"], 2);
  EXPECT_EQ(api_.Call("POST", "/v1/tasks/" + std::to_string(t1["id"].get<int64_t>()) + "/heartbeat",
                      json{{"attempt_id", t1["attempt_id"]}})
                .status()
                .code(),
            StatusCode::kFailedPrecondition);
}

TEST_F(KickoffdTest, RestartKeepsEveryState) {
  auto r = api_.Call("POST", "/v1/batches", DemoBody(1));
  ASSERT_TRUE(r.ok());
  const std::string batch = std::to_string((*r)["id"].get<int64_t>());
  auto lease =
      api_.Call("POST", "/v1/lease", json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 2}});
  ASSERT_EQ((*lease)["tasks"].size(), 2u);
  const json a = (*lease)["tasks"][0];
  ASSERT_TRUE(
      api_.Call("POST", "/v1/tasks/" + std::to_string(a["id"].get<int64_t>()) + "/complete",
                json{{"attempt_id", a["attempt_id"]},
                     {"success", true},
                     {"result", {{"outcome", "completed"}, {"left_score", 0}, {"right_score", 0}}}})
          .ok());
  daemon_.proc().Signal(SIGTERM);
  auto st = daemon_.proc().Wait(10s);
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0);

  Daemon again(dir_.File("data"), 60);
  client::ApiClient api(again.Endpoint());
  auto show = api.Call("GET", "/v1/batches/" + batch);
  ASSERT_TRUE(show.ok()) << show.status().ToString();
  EXPECT_EQ((*show)["tasks"]["match"]["done"], 1);
  EXPECT_EQ((*show)["tasks"]["match"]["leased"], 1);
  EXPECT_EQ((*show)["tasks"]["match"]["queued"], 10);
  // The surviving lease can still complete with its attempt id.
  const json b = (*lease)["tasks"][1];
  EXPECT_TRUE(
      api.Call(
             "POST", "/v1/tasks/" + std::to_string(b["id"].get<int64_t>()) + "/complete",
             json{{"attempt_id", b["attempt_id"]}, {"success", false}, {"error", "timeout: test"}})
          .ok());
}

TEST_F(KickoffdTest, TokensAreRequiredEverywhereButHealth) {
  client::ApiClient anonymous(daemon_.Endpoint(false));
  auto health = anonymous.Raw("GET", "/v1/health", "", false);
  ASSERT_TRUE(health.ok());
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(anonymous.Raw("GET", "/v1/batches", "", false)->status, 401);
  EXPECT_EQ(anonymous.Raw("GET", "/metrics", "", false)->status, 401);
  client::Endpoint wrong = daemon_.Endpoint();
  wrong.token = "not-the-token";
  client::ApiClient bad(wrong);
  auto r = bad.Raw("GET", "/v1/batches");
  EXPECT_EQ(r->status, 401);
  EXPECT_THAT(r->body, HasSubstr("\"error\":\"unauthorized\""));
  // The token file is private.
  auto perms = std::filesystem::status(dir_.File("data/token")).permissions();
  EXPECT_EQ(perms & (std::filesystem::perms::group_all | std::filesystem::perms::others_all),
            std::filesystem::perms::none);
}

TEST_F(KickoffdTest, BytesThatAreNotUtf8InATargetGetAnAnswerNotADroppedConnection) {
  // The error detail quotes the target: before, building the reply threw and
  // the connection was dropped with 0 bytes.
  for (const char* target : {"/v1/batches/%FF", "/v1/batches?label=%FF%FE",
                             "/v1/tasks/1/artifacts/%FF", "/v1/datasets?batch=%FF"}) {
    auto r = api_.Raw("GET", target);
    ASSERT_TRUE(r.ok()) << target << ": " << r.status().ToString();
    // No batch has that label: an empty list. The others are refused with a 4xx.
    const bool list = std::string(target).find("label=") != std::string::npos;
    EXPECT_TRUE(list ? r->status == 200 : r->status >= 400 && r->status < 500)
        << target << ": " << r->body;
    EXPECT_TRUE(json::accept(r->body)) << r->body;
  }
  client::ApiClient anonymous(daemon_.Endpoint(false));
  auto health = anonymous.Raw("GET", "/v1/health?x=%FF", "", false);
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(health->status, 200);
  // A body deeper than the parser's limit is a 400 that says where.
  std::string deep = "{\"worker\": " + std::string(10'000, '[') + std::string(10'000, ']') + "}";
  auto lease = api_.Raw("POST", "/v1/lease", deep);
  ASSERT_TRUE(lease.ok());
  EXPECT_EQ(lease->status, 400);
  EXPECT_THAT(lease->body, HasSubstr("nested deeper than 64 levels"));
  EXPECT_EQ(anonymous.Raw("GET", "/v1/health", "", false)->status, 200);
}

TEST_F(KickoffdTest, BadInputGetsItsFourHundredAndTheDaemonKeepsServing) {
  auto raw = api_.Raw("POST", "/v1/batches", "{\"spec\": ");
  EXPECT_EQ(raw->status, 400);
  EXPECT_THAT(raw->body, HasSubstr("parse error at line 1"));

  json wrong_type = DemoBody();
  wrong_type["spec"]["matchups"][2]["rounds"] = "three";
  raw = api_.Raw("POST", "/v1/batches", wrong_type.dump());
  EXPECT_EQ(raw->status, 400);
  EXPECT_THAT(raw->body, HasSubstr("/spec/matchups/2/rounds: must be a positive integer"));

  json unknown = DemoBody();
  unknown["spec"]["matchups"][0]["left"] = "Nobody2020";
  raw = api_.Raw("POST", "/v1/batches", unknown.dump());
  EXPECT_EQ(raw->status, 400);
  EXPECT_THAT(raw->body, HasSubstr("/spec/matchups/0/left: unknown team \\\"Nobody2020\\\""));

  raw = api_.Raw("POST", "/v1/batches", std::string(2 << 20, ' '));
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw->status, 413);

  raw = api_.Raw("POST", "/v1/lease", R"({"worker": "w", "kinds": ["match"], "slots": "2"})");
  EXPECT_EQ(raw->status, 400);
  EXPECT_THAT(raw->body, HasSubstr("/slots: must be an integer"));

  EXPECT_EQ(api_.Raw("GET", "/v1/nothing")->status, 404);
  EXPECT_TRUE(api_.Call("GET", "/v1/health").ok());
  EXPECT_TRUE(api_.Call("GET", "/v1/batches").ok());
  EXPECT_TRUE(daemon_.proc().Running());
}

// Sends a PUT of `declared` bytes whose body holds only `body`, on a raw
// connection (returned, open).
int SendPartialPut(int port, const std::string& token, const std::string& target, size_t declared,
                   const std::string& body) {
  int fd = ConnectLoopback(port);
  const std::string head = "PUT " + target + " HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                           token + "\r\nContent-Length: " + std::to_string(declared) + "\r\n\r\n";
  const std::string all = head + body;
  EXPECT_EQ(::send(fd, all.data(), all.size(), MSG_NOSIGNAL), static_cast<ssize_t>(all.size()));
  return fd;
}

std::string ReadAll(int fd) {
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) {
    out.append(buf, static_cast<size_t>(n));
  }
  return out;
}

TEST(KickoffdUploadTest, AnUploadCutOffIsResumedWhereItStopped) {
  TempDir dir;
  Daemon daemon(dir.File("data"), 60);
  client::ApiClient api(daemon.Endpoint());
  ASSERT_TRUE(api.Call("POST", "/v1/batches", DemoBody(1)).ok());
  auto lease =
      api.Call("POST", "/v1/lease", json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok());
  const json task = (*lease)["tasks"][0];
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  const std::string attempt = client::UrlEncode(task["attempt_id"]);
  std::string content;
  for (int i = 0; content.size() < 300000; ++i) {
    content += std::to_string(i * 7919) + ",";
  }
  const std::string file = dir.Write("game.rcg.gz", content);
  const std::string put = "/v1/tasks/" + tid + "/artifacts/game.rcg.gz?attempt_id=" + attempt +
                          "&size=" + std::to_string(content.size()) +
                          "&sha256=" + Sha256Hex(content);
  const std::string state = "/v1/tasks/" + tid + "/uploads/game.rcg.gz?attempt_id=" + attempt;
  EXPECT_EQ(api.Call("GET", state)->at("received"), 0);

  // The first connection sends 100000 bytes and goes away: they are kept.
  ::close(SendPartialPut(daemon.Endpoint().port, daemon.Endpoint().token, put, content.size(),
                         content.substr(0, 100000)));
  ASSERT_TRUE(WaitFor([&] { return api.Call("GET", state)->value("received", 0) == 100000; }, 5s))
      << api.Call("GET", state)->dump();
  EXPECT_FALSE(api.Call("GET", state)->at("complete").get<bool>());

  // Resuming past what arrived is refused; a body longer than the rest too.
  auto past = api.Upload(put + "&offset=150000", file, 150000);
  EXPECT_EQ(past.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(past.status().message(),
              HasSubstr("cannot resume game.rcg.gz at byte 150000: kickoffd has 100000"));
  EXPECT_EQ(api.Upload(put + "&offset=100000", file, 60000).status().code(),
            StatusCode::kResourceExhausted);
  EXPECT_EQ(api.Call("GET", state)->at("received"), 100000);

  // A second connection takes over at 60000 (less than arrived is fine) and
  // stalls at 80000; a third resumes there and finishes. The second, still
  // open, then sends more: refused, and the file is not touched.
  int second =
      SendPartialPut(daemon.Endpoint().port, daemon.Endpoint().token, put + "&offset=60000",
                     content.size() - 60000, content.substr(60000, 20000));
  ASSERT_TRUE(WaitFor([&] { return api.Call("GET", state)->value("received", 0) == 80000; }, 5s));
  auto resumed = api.Upload(put + "&offset=80000", file, 80000);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  const std::string more = content.substr(80000, 5000);
  ::send(second, more.data(), more.size(), MSG_NOSIGNAL);
  ::shutdown(second, SHUT_WR);
  EXPECT_THAT(ReadAll(second), HasSubstr("409"));
  ::close(second);

  auto whole = api.Call("GET", state);
  ASSERT_TRUE(whole.ok());
  EXPECT_TRUE((*whole)["complete"].get<bool>());
  EXPECT_EQ((*whole)["sha256"], Sha256Hex(content));
  auto done =
      api.Call("POST", "/v1/tasks/" + tid + "/complete",
               json{{"attempt_id", task["attempt_id"]},
                    {"success", true},
                    {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}},
                    {"artifacts", {"game.rcg.gz"}}});
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  const std::string back = dir.File("back");
  ASSERT_TRUE(api.Download("/v1/tasks/" + tid + "/artifacts/game.rcg.gz", back).ok());
  EXPECT_EQ(ReadFile(back), content);
  auto metrics = api.Raw("GET", "/metrics");
  EXPECT_THAT(metrics->body, HasSubstr("kickoff_uploads_resumed_total 1"));
  EXPECT_THAT(metrics->body, HasSubstr("kickoff_upload_bytes_resumed_total 80000"));
  // The attempt is over: its upload state is no longer served.
  EXPECT_EQ(api.Call("GET", state).status().code(), StatusCode::kFailedPrecondition);
}

// The value of a counter in kickoffd's /metrics (-1 when it is not there).
int64_t Counter(client::ApiClient& api, const std::string& name) {
  auto m = api.Raw("GET", "/metrics");
  const std::string key = "\n" + name + " ";
  const size_t at = m.ok() ? m->body.find(key) : std::string::npos;
  return at == std::string::npos ? -1 : std::stoll(m->body.substr(at + key.size()));
}

// Long on purpose: one upload's story (parts, refused offsets, the end, a
// restart of kickoffd between the parts of a second file), step after step.
TEST(KickoffdUploadTest, AFileStillBeingWrittenArrivesInPartsAndOnlyItsEndIsHashedThen) {
  TempDir dir;
  auto daemon = std::make_unique<Daemon>(dir.File("data"), 60);
  auto api = std::make_unique<client::HttpCoordinator>(daemon->Endpoint());
  ASSERT_TRUE(api->http().Call("POST", "/v1/batches", DemoBody(1)).ok());
  auto lease = api->http().Call("POST", "/v1/lease",
                                json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok());
  const json task = (*lease)["tasks"][0];
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  const client::routes::ArtifactPut base{task["id"].get<int64_t>(), "game.rcg.gz",
                                         task["attempt_id"].get<std::string>()};
  const std::string base_url = client::routes::ArtifactUpload(base);
  std::string content;
  for (int i = 0; content.size() < 300000; ++i) {
    content += std::to_string(i * 7919) + ",";
  }
  const std::string file = dir.Write("game.rcg.gz", content.substr(0, 100000));
  auto grow_to = [&](size_t n) {
    std::ofstream(file, std::ios::app)
        << content.substr(std::filesystem::file_size(file), n - std::filesystem::file_size(file));
  };

  // Parts of at least 1000 bytes: 100000, nothing while the file stands
  // still, then 150000 more.
  worker::GrowingUpload parts(file, base, 1000);
  parts.SendPart(*api);
  EXPECT_EQ(parts.sent(), 100000);
  parts.SendPart(*api);
  EXPECT_EQ(parts.parts(), 1);
  grow_to(250000);
  parts.SendPart(*api);
  ASSERT_EQ(parts.parts(), 2) << parts.why();
  EXPECT_EQ(api->http()
                .Call("GET", "/v1/tasks/" + tid + "/uploads/game.rcg.gz?attempt_id=" +
                                 client::UrlEncode(task["attempt_id"]))
                ->at("received"),
            250000);

  // A part starts within what kickoffd holds, and only with the rest of the
  // query right.
  auto wrong = api->http().Raw("PUT", base_url + "&offset=250001&partial=1", "abc");
  EXPECT_EQ(wrong->status, 409) << wrong->body;
  EXPECT_THAT(wrong->body,
              HasSubstr("cannot append to game.rcg.gz at byte 250001: kickoffd has 250000"));
  EXPECT_EQ(api->http().Raw("PUT", base_url + "&offset=250000&partial=yes", "abc")->status, 400);
  EXPECT_EQ(
      api->http()
          .Raw("PUT",
               "/v1/tasks/" + tid + "/artifacts/game.rcg.gz?attempt_id=other&offset=0&partial=1",
               "abc")
          ->status,
      409);

  // The file complete: its digest from the parts' hash and the end alone,
  // which is all the final upload sends.
  grow_to(content.size());
  std::optional<FileDigest> whole = parts.Finish();
  ASSERT_TRUE(whole.has_value());
  EXPECT_EQ(whole->sha256, Sha256Hex(content));
  EXPECT_EQ(whole->size, static_cast<int64_t>(content.size()));
  const std::string put =
      base_url + "&size=" + std::to_string(content.size()) + "&sha256=" + whole->sha256;
  auto end = api->http().Upload(put + "&offset=250000", file, 250000);
  ASSERT_TRUE(end.ok()) << end.status().ToString();
  EXPECT_EQ(Counter(api->http(), "kickoff_upload_parts_total"), 2);
  EXPECT_EQ(Counter(api->http(), "kickoff_upload_part_bytes_total"), 250000);
  EXPECT_EQ(Counter(api->http(), "kickoff_upload_bytes_rehashed_total"), 0);
  EXPECT_EQ(Counter(api->http(), "kickoff_uploads_resumed_total"),
            0);  // parts are not a resumption

  // Another artifact in parts across a restart of kickoffd: the kept hash is
  // gone, so the final upload hashes the part again, and the file is right.
  const std::string rcl = dir.Write("text.rcl.gz", content.substr(0, 120000));
  const client::routes::ArtifactPut rcl_base{task["id"].get<int64_t>(), "text.rcl.gz",
                                             task["attempt_id"].get<std::string>()};
  const std::string rcl_base_url = client::routes::ArtifactUpload(rcl_base);
  worker::GrowingUpload rcl_parts(rcl, rcl_base, 1);
  rcl_parts.SendPart(*api);
  ASSERT_EQ(rcl_parts.sent(), 120000) << rcl_parts.why();
  api.reset();
  daemon.reset();
  daemon = std::make_unique<Daemon>(dir.File("data"), 60);
  api = std::make_unique<client::HttpCoordinator>(daemon->Endpoint());
  std::ofstream(rcl, std::ios::app) << content.substr(120000);
  std::optional<FileDigest> rcl_whole = rcl_parts.Finish();
  ASSERT_TRUE(rcl_whole.has_value());
  auto rcl_end = api->http().Upload(rcl_base_url + "&size=" + std::to_string(content.size()) +
                                        "&sha256=" + rcl_whole->sha256 + "&offset=120000",
                                    rcl, 120000);
  ASSERT_TRUE(rcl_end.ok()) << rcl_end.status().ToString();
  EXPECT_EQ(Counter(api->http(), "kickoff_upload_bytes_rehashed_total"), 120000);

  auto done = api->http().Call(
      "POST", "/v1/tasks/" + tid + "/complete",
      json{{"attempt_id", task["attempt_id"]},
           {"success", true},
           {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}},
           {"artifacts", {"game.rcg.gz", "text.rcl.gz"}}});
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  for (const char* name : {"game.rcg.gz", "text.rcl.gz"}) {
    const std::string back = dir.File(std::string("back.") + name);
    ASSERT_TRUE(api->http().Download("/v1/tasks/" + tid + "/artifacts/" + name, back).ok());
    EXPECT_EQ(ReadFile(back), content) << name;
  }
}

TEST(KickoffdUploadTest, APartCutOffIsSentAgainFromWhereTheLastOneEnded) {
  TempDir dir;
  Daemon daemon(dir.File("data"), 60);
  client::HttpCoordinator api(daemon.Endpoint());
  ASSERT_TRUE(api.http().Call("POST", "/v1/batches", DemoBody(1)).ok());
  auto lease = api.http().Call("POST", "/v1/lease",
                               json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok());
  const json task = (*lease)["tasks"][0];
  const std::string tid = std::to_string(task["id"].get<int64_t>());
  const client::routes::ArtifactPut base{task["id"].get<int64_t>(), "game.rcg.gz",
                                         task["attempt_id"].get<std::string>()};
  const std::string base_url = client::routes::ArtifactUpload(base);
  std::string content;
  for (int i = 0; content.size() < 300000; ++i) {
    content += std::to_string(i * 104729) + ";";
  }
  const std::string file = dir.Write("game.rcg.gz", content.substr(0, 100000));
  worker::GrowingUpload parts(file, base, 1);
  parts.SendPart(api);
  ASSERT_EQ(parts.sent(), 100000) << parts.why();

  // The next part goes through a link that goes silent after 50 kB: it fails
  // after the client's timeout, the parts go on, and the one after it starts
  // again at 100000 on a new connection (kickoffd cuts what the silent one
  // left, and hashes its first 100000 bytes again: their kept hash went with
  // the part cut off).
  TcpProxy proxy(daemon.Endpoint().port);
  proxy.HoldAfter("/artifacts/game.rcg.gz", 50000, 1);
  client::Endpoint via = daemon.Endpoint();
  via.port = static_cast<uint16_t>(proxy.port());
  via.timeout = 1s;
  client::HttpCoordinator slow(via);
  std::ofstream(file, std::ios::app) << content.substr(100000, 150000);
  parts.SendPart(slow);
  EXPECT_EQ(proxy.held(), 1);
  EXPECT_FALSE(parts.broken()) << parts.why();
  EXPECT_EQ(parts.sent(), 100000);
  parts.SendPart(slow);
  ASSERT_EQ(parts.sent(), 250000) << parts.why();
  EXPECT_EQ(Counter(api.http(), "kickoff_upload_bytes_rehashed_total"), 100000);

  std::ofstream(file, std::ios::app) << content.substr(250000);
  std::optional<FileDigest> whole = parts.Finish();
  ASSERT_TRUE(whole.has_value());
  EXPECT_EQ(whole->sha256, Sha256Hex(content));
  auto end = api.http().Upload(base_url + "&size=" + std::to_string(content.size()) +
                                   "&sha256=" + whole->sha256 + "&offset=250000",
                               file, 250000);
  ASSERT_TRUE(end.ok()) << end.status().ToString();
  EXPECT_EQ(Counter(api.http(), "kickoff_upload_bytes_rehashed_total"), 100000);  // the end alone
  auto state = api.http().Call("GET", "/v1/tasks/" + tid + "/uploads/game.rcg.gz?attempt_id=" +
                                          client::UrlEncode(task["attempt_id"]));
  ASSERT_TRUE(state.ok());
  EXPECT_EQ((*state)["sha256"], Sha256Hex(content));
}

TEST(GrowingUploadTest, AFileReplacedOrCutStopsThePartsAndTheUploadIsWhole) {
  TempDir dir;
  const std::string file = dir.Write("log.gz", std::string(5000, 'a'));
  // No kickoffd at all: parts are tried again, 5 in a row, then stopped, and
  // Finish() says to send the file whole.
  client::HttpCoordinator nowhere(*client::Endpoint::Parse("127.0.0.1:1"));
  worker::GrowingUpload unreachable(file, {1, "log.gz", "a"}, 1);
  for (int i = 0; i < 4; ++i) {
    unreachable.SendPart(nowhere);
  }
  EXPECT_FALSE(unreachable.broken());
  unreachable.SendPart(nowhere);
  EXPECT_TRUE(unreachable.broken());
  EXPECT_THAT(unreachable.why(), HasSubstr("could not be reached for 5 parts in a row"));
  EXPECT_FALSE(unreachable.Finish().has_value());

  TempDir data_dir;
  Daemon daemon(data_dir.File("data"), 60);
  client::HttpCoordinator api(daemon.Endpoint());
  ASSERT_TRUE(api.http().Call("POST", "/v1/batches", DemoBody(1)).ok());
  auto lease = api.http().Call("POST", "/v1/lease",
                               json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 2}});
  ASSERT_TRUE(lease.ok());
  std::vector<client::routes::ArtifactPut> bases;
  for (const json& t : (*lease)["tasks"]) {
    bases.push_back({t["id"].get<int64_t>(), "log.gz", t["attempt_id"].get<std::string>()});
  }
  ASSERT_EQ(bases.size(), 2u);
  // A part refused (an attempt that is not the task's) stops the parts at once.
  client::routes::ArtifactPut stale = bases[0];
  stale.attempt_id += "x";
  worker::GrowingUpload refused(file, stale, 1);
  refused.SendPart(api);
  EXPECT_THAT(refused.why(), HasSubstr("a part was refused"));
  EXPECT_THAT(refused.why(), HasSubstr("stale attempt"));
  EXPECT_FALSE(refused.Finish().has_value());

  worker::GrowingUpload replaced(file, bases[0], 1);
  replaced.SendPart(api);
  ASSERT_EQ(replaced.parts(), 1) << replaced.why();
  const std::string other = dir.Write("other.gz", std::string(9000, 'b'));
  std::filesystem::rename(other, file);
  replaced.SendPart(api);
  EXPECT_THAT(replaced.why(), HasSubstr("was replaced"));
  EXPECT_FALSE(replaced.Finish().has_value());

  worker::GrowingUpload cut(file, bases[1], 1);
  cut.SendPart(api);
  ASSERT_EQ(cut.parts(), 1) << cut.why();
  std::filesystem::resize_file(file, 100);
  EXPECT_FALSE(cut.Finish().has_value());
  EXPECT_THAT(cut.why(), HasSubstr("is not the file the parts came from"));
}

TEST(KickoffdStartTest, RefusesNonLoopbackWithoutToken) {
  TempDir dir;
  Subprocess p({BinaryPath("kickoffd"), "--data", dir.File("d"), "--listen", "0.0.0.0:0"}, "",
               dir.File("o"), dir.File("e"));
  auto st = p.Wait(10s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 2);
  EXPECT_THAT(ReadFile(dir.File("e")), HasSubstr("without --token-file"));
}

}  // namespace
}  // namespace kickoff::testing
