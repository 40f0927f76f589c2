// The hostile-input suite's HTTP cases (issue 37) against a real kickoffd on
// loopback, on raw sockets so that a request can be sent in parts: bodies
// announced to routes that take none or to callers not yet known are
// answered before a byte of them is sent (and cost kickoffd no memory), a
// chunked body too large for a dashboard route gets its 413, HEAD of every
// GET route of the tables (ApiRouter's, UiRouter's, every asset and a
// download) is its GET without the body on a connection that goes on, API
// and download answers say nosniff, and kickoffd --behind-tls makes the
// session cookie Secure.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "client/api_client.h"
#include "core/sha256.h"
#include "orchestrator/api_routes.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/ui_assets.h"
#include "orchestrator/ui_routes.h"
#include "tests/support/daemon.h"
#include "tests/support/subprocess.h"
#include "tests/support/tcp_proxy.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::AnyOf;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

struct RawReply {
  int status = 0;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;

  std::string Header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? "" : it->second;
  }
};

// One connection on a raw socket: requests written as bytes, answers read
// one at a time (a HEAD's without a body, as a client must). Every read
// waits at most 5 s: an answer that needs the rest of a body never comes.
class RawConnection {
 public:
  explicit RawConnection(int port) : fd_(ConnectLoopback(port)) {
    timeval tv{5, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~RawConnection() {
    if (fd_ >= 0) {
      ::close(fd_);
    }
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool Send(const std::string& bytes) {
    size_t at = 0;
    while (at < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
      if (n <= 0) {
        return false;
      }
      at += static_cast<size_t>(n);
    }
    return true;
  }
  // The next answer; nullopt when none came whole (closed, timed out, not HTTP).
  std::optional<RawReply> Read(bool head = false) {
    size_t end = 0;
    while ((end = pending_.find("\r\n\r\n")) == std::string::npos) {
      if (!Fill()) {
        return std::nullopt;
      }
    }
    const std::string text = pending_.substr(0, end);
    pending_.erase(0, end + 4);
    if (text.rfind("HTTP/1.1 ", 0) != 0 || text.size() < 12) {
      return std::nullopt;
    }
    RawReply r;
    r.status = std::atoi(text.c_str() + 9);
    for (size_t at = text.find("\r\n"); at != std::string::npos;) {
      const size_t next = text.find("\r\n", at + 2);
      const std::string line =
          text.substr(at + 2, next == std::string::npos ? next : next - at - 2);
      const size_t colon = line.find(':');
      std::string name = line.substr(0, colon);
      std::transform(name.begin(), name.end(), name.begin(), ::tolower);
      r.headers[name] = colon == std::string::npos ? "" : line.substr(colon + 2);
      at = next;
    }
    const size_t length = head ? 0 : std::stoul("0" + r.Header("content-length"));
    while (pending_.size() < length) {
      if (!Fill()) {
        return std::nullopt;
      }
    }
    r.body = pending_.substr(0, length);
    pending_.erase(0, length);
    return r;
  }
  int fd() const { return fd_; }
  // Whether kickoffd closed the connection (after what it sent).
  bool ClosedByPeer() {
    while (Fill()) {
    }
    return closed_;
  }

 private:
  bool Fill() {
    char buf[65536];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) {
      closed_ = n == 0 || errno == ECONNRESET;
      return false;
    }
    pending_.append(buf, static_cast<size_t>(n));
    return true;
  }

  int fd_;
  std::string pending_;
  bool closed_ = false;
};

std::string RequestHead(const std::string& method, const std::string& target,
                        const std::string& headers = "") {
  return method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers + "\r\n";
}

// A route's pattern with its ids and names filled in.
std::string Fill(std::string pattern, const std::map<std::string, std::string>& values) {
  for (const auto& [key, value] : values) {
    for (size_t at; (at = pattern.find(key)) != std::string::npos;) {
      pattern.replace(at, key.size(), value);
    }
  }
  return pattern;
}

// Every route of kickoffd's tables as "METHOD /pattern", and the artifact
// routes HttpServer streams itself.
std::vector<std::string> EveryRoute(const std::string& scratch_dir) {
  auto c = orchestrator::Coordinator::Open(scratch_dir, {});
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  std::vector<std::string> all = orchestrator::ApiRouter(**c).Routes();
  for (const std::string& r : orchestrator::UiRouter::Routes()) {
    all.push_back(r);
  }
  all.push_back("GET /v1/tasks/:task/artifacts/:name");
  all.push_back("PUT /v1/tasks/:task/artifacts/:name");
  return all;
}

class HostileHttpTest : public ::testing::Test {
 protected:
  HostileHttpTest() : daemon_(dir_.File("data"), 60), api_(daemon_.Endpoint()) {}

  int port() const { return daemon_.Endpoint().port; }
  // A finished batch with one played match and its stored log: the
  // batch's id, the task's and its attempt.
  void PlayOneMatch() {
    auto submitted = api_.Call("POST", "/v1/batches", DemoBody(1));
    ASSERT_TRUE(submitted.ok()) << submitted.status().ToString();
    batch_ = std::to_string((*submitted)["id"].get<int64_t>());
    auto lease =
        api_.Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
    ASSERT_TRUE(lease.ok()) << lease.status().ToString();
    const json t = (*lease)["tasks"][0];
    task_ = std::to_string(t["id"].get<int64_t>());
    attempt_ = t["attempt_id"].get<std::string>();
    const std::string content(5000, 'g');
    const std::string file = dir_.Write("game.rcg.gz", content);
    ASSERT_TRUE(api_.Upload("/v1/tasks/" + task_ +
                                "/artifacts/game.rcg.gz?attempt_id=" + client::UrlEncode(attempt_) +
                                "&size=5000&sha256=" + Sha256Hex(content),
                            file)
                    .ok());
    auto done = api_.Call(
        "POST", "/v1/tasks/" + task_ + "/complete",
        json{{"attempt_id", attempt_},
             {"success", true},
             {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}},
             {"artifacts", {"game.rcg.gz"}}});
    ASSERT_TRUE(done.ok()) << done.status().ToString();
    // Cancelled, the batch is finished: its views no longer change with the clock.
    ASSERT_TRUE(api_.Call("POST", "/v1/batches/" + batch_ + "/cancel").ok());
  }
  // A dashboard session: the Cookie header's value.
  std::string LogIn() {
    auto code = api_.Call("POST", "/v1/ui/codes");
    EXPECT_TRUE(code.ok()) << code.status().ToString();
    RawConnection c(port());
    EXPECT_TRUE(c.Send(RequestHead("GET", "/ui/login?code=" + (*code)["code"].get<std::string>())));
    std::optional<RawReply> r = c.Read();
    EXPECT_TRUE(r.has_value());
    const std::string set = r ? r->Header("set-cookie") : "";
    return set.substr(0, set.find(';'));
  }
  bool Healthy() {
    RawConnection c(port());
    std::optional<RawReply> r;
    return c.Send(RequestHead("GET", "/v1/health")) && (r = c.Read()) && r->status == 200;
  }

  TempDir dir_;
  Daemon daemon_;
  client::ApiClient api_;
  std::string batch_, task_, attempt_;
};

TEST_F(HostileHttpTest, HeadOfEveryGetRouteIsItsGetWithoutTheBodyAndTheConnectionGoesOn) {
  PlayOneMatch();
  const std::string credentials =
      "Authorization: Bearer " + daemon_.Endpoint().token + "\r\nCookie: " + LogIn() + "\r\n";
  std::vector<std::string> targets;
  for (const std::string& route : EveryRoute(dir_.File("routes"))) {
    if (route.rfind("GET ", 0) != 0) {
      continue;
    }
    const std::string pattern = route.substr(4);
    if (pattern.find(":name") != std::string::npos && pattern.rfind("/ui/", 0) == 0) {
      for (const orchestrator::UiFile& f : orchestrator::EmbeddedUiFiles()) {
        targets.push_back(Fill(pattern, {{":name", std::string(f.name)}}));
      }
      continue;
    }
    targets.push_back(
        Fill(pattern,
             {{":batch", batch_}, {":task", task_}, {":id", task_}, {":name", "game.rcg.gz"}}) +
        "?attempt_id=" + client::UrlEncode(attempt_));
  }
  targets.push_back("/v1/tasks/" + task_ + "/artifacts/game.rcg.gz?info=1");
  targets.push_back("/v1/nothing/here");  // a 404 is a GET answer too
  ASSERT_GT(targets.size(), 20u);
  size_t found = 0;
  for (const std::string& target : targets) {
    SCOPED_TRACE(target);
    RawConnection c(port());
    // GET, HEAD and another GET on one connection, sent at once.
    ASSERT_TRUE(c.Send(RequestHead("GET", target, credentials) +
                       RequestHead("HEAD", target, credentials) +
                       RequestHead("GET", "/v1/health", credentials)));
    std::optional<RawReply> get = c.Read();
    ASSERT_TRUE(get.has_value());
    std::optional<RawReply> head = c.Read(true);
    ASSERT_TRUE(head.has_value());
    EXPECT_EQ(head->status, get->status) << get->body.substr(0, 200);
    EXPECT_EQ(head->Header("content-length"), std::to_string(get->body.size()));
    EXPECT_EQ(head->headers, get->headers);
    found += get->status == 200 ? 1 : 0;
    // Had the HEAD's answer carried a body, this would read it as an answer.
    std::optional<RawReply> next = c.Read();
    ASSERT_TRUE(next.has_value()) << "the bytes after a HEAD's answer were not an answer";
    EXPECT_EQ(next->status, 200);
    EXPECT_EQ(next->body, R"({"ok":true})");
  }
  EXPECT_GE(found, targets.size() - 4);  // all but the 404s: no asset index.html, no route, ...
  EXPECT_TRUE(Healthy());
}

TEST_F(HostileHttpTest, ABodyAnnouncedWithoutCredentialsIsRefusedBeforeItIsSent) {
  PlayOneMatch();
  int refused = 0;
  for (const std::string& route : EveryRoute(dir_.File("routes"))) {
    const std::string method = route.substr(0, route.find(' '));
    const std::string target =
        Fill(route.substr(route.find(' ') + 1),
             {{":batch", batch_}, {":task", task_}, {":id", task_}, {":name", "app.js"}});
    for (const std::string& m : method == "GET" ? std::vector<std::string>{"GET", "HEAD"}
                                                : std::vector<std::string>{method}) {
      SCOPED_TRACE(m + " " + target);
      RawConnection c(port());
      // The head alone: an answer that waited for the mebibyte would not come.
      ASSERT_TRUE(c.Send(RequestHead(m, target,
                                     "Content-Type: application/json\r\n"
                                     "Content-Length: 1048576\r\n")));
      std::optional<RawReply> r = c.Read(m == "HEAD");
      if (!r) {
        ADD_FAILURE() << "no answer before the body";
        continue;
      }
      EXPECT_THAT(r->status, AnyOf(400, 401, 413)) << r->body;
      EXPECT_EQ(r->Header("connection"), "close");
      EXPECT_TRUE(c.ClosedByPeer());
      ++refused;
    }
  }
  EXPECT_GT(refused, 25);
  EXPECT_TRUE(Healthy());
}

TEST_F(HostileHttpTest, AHundredBodiesWithoutCredentialsHeldOpenCostKickoffdNoMebibyteEach) {
  const pid_t pid = daemon_.proc().pid();
  auto peak_kb = [&] {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("VmHWM:", 0) == 0) {
        return std::stoll(line.substr(6));
      }
    }
    return -1LL;
  };
  ASSERT_TRUE(Healthy());
  const long long before = peak_kb();
  // Each sends all of its mebibyte but the last byte, which a reader of the
  // body would wait for, holding the rest.
  const std::string body((1 << 20) - 1, '[');
  std::vector<std::unique_ptr<RawConnection>> many;
  std::vector<pollfd> waiting;
  for (int i = 0; i < 100; ++i) {
    many.push_back(std::make_unique<RawConnection>(port()));
    (void)many.back()->Send(RequestHead(i % 2 ? "POST" : "GET", i % 2 ? "/ui/logout" : "/v1/health",
                                        "Content-Length: 1048576\r\n") +
                            body);
    waiting.push_back({many.back()->fd(), POLLIN, 0});
  }
  // Every answer waited for at once, for at most 5 s (by then what the
  // kernel's buffers took from the clients has reached kickoffd).
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  size_t ready = 0;
  while (ready < waiting.size() && std::chrono::steady_clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    ::poll(waiting.data(), waiting.size(), static_cast<int>(left.count()) + 1);
    ready = static_cast<size_t>(std::count_if(waiting.begin(), waiting.end(),
                                              [](const pollfd& p) { return p.revents != 0; }));
  }
  const long long grown = peak_kb() - before;
  EXPECT_LT(grown, 32 * 1024) << "kickoffd's peak RSS grew by " << grown << " kB";
  ASSERT_EQ(ready, waiting.size()) << "connections without an answer before their body's end";
  for (auto& c : many) {
    std::optional<RawReply> r = c->Read();
    ASSERT_TRUE(r.has_value());
    EXPECT_THAT(r->status, AnyOf(400, 413));
  }
  EXPECT_TRUE(Healthy());
}

TEST_F(HostileHttpTest, AChunkedBodyOnADashboardRouteIsA413NotADroppedConnection) {
  const std::string token = "Authorization: Bearer " + daemon_.Endpoint().token + "\r\n";
  const std::pair<std::string, std::string> cases[] = {
      {"/ui/logout", "Cookie: " + LogIn() + "\r\n"},
      {"/v1/ui/codes", token},  // its body is read with the token, up to 1 KiB
  };
  for (const auto& [target, credentials] : cases) {
    SCOPED_TRACE(target);
    RawConnection c(port());
    const std::string chunk(1 << 20, 'x');
    char size[32];
    std::snprintf(size, sizeof size, "%zx\r\n", chunk.size() + 1);
    ASSERT_TRUE(
        c.Send(RequestHead("POST", target, credentials + "Transfer-Encoding: chunked\r\n")));
    c.Send(std::string(size) + chunk + "x\r\n0\r\n\r\n");
    std::optional<RawReply> r = c.Read();
    ASSERT_TRUE(r.has_value()) << "the connection was dropped without an answer";
    EXPECT_EQ(r->status, 413);
    EXPECT_THAT(r->body, AnyOf(HasSubstr("the dashboard's routes take no body"),
                               HasSubstr("the body is larger than 1024 bytes")));
  }
  // kickoff ui's {} still gets its code.
  RawConnection ui(port());
  ASSERT_TRUE(ui.Send(RequestHead("POST", "/v1/ui/codes", token + "Content-Length: 2\r\n") + "{}"));
  std::optional<RawReply> code = ui.Read();
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(code->status, 201) << code->body;
  // Past the JSON limit on an API route, with the token: 413 too.
  RawConnection c(port());
  ASSERT_TRUE(c.Send(RequestHead(
      "POST", "/v1/lease",
      "Authorization: Bearer " + daemon_.Endpoint().token + "\r\nTransfer-Encoding: chunked\r\n")));
  c.Send("100001\r\n" + std::string(0x100001, ' ') + "\r\n0\r\n\r\n");
  std::optional<RawReply> r = c.Read();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, 413);
  EXPECT_TRUE(Healthy());
}

// A target kickoffd cannot read is a 400 that says why, on every route,
// the streaming ones too, once the request is authenticated; in a path a
// '+' is a plus.
TEST_F(HostileHttpTest, ATargetThatCannotBeReadIsA400SayingWhy) {
  PlayOneMatch();
  const std::string auth = "Authorization: Bearer " + daemon_.Endpoint().token + "\r\n";
  const std::string artifacts = "/v1/tasks/" + task_ + "/artifacts/";
  const std::vector<std::tuple<std::string, std::string, std::string, int, std::string>> cases = {
      {"GET", "/v1/batches/%zz", auth, 400, "a '%' not followed by two hex digits at byte 12"},
      {"GET", artifacts + "game.rcg.gz%0", auth, 400, "a '%' not followed by two hex digits"},
      {"GET", artifacts + "a%00b", auth, 400, "an encoded NUL in a path segment"},
      {"PUT", artifacts + "x.gz?attempt_id=" + attempt_ + "&size=4&offset=%G1",
       auth + "Content-Length: 4\r\n", 400, "a '%' not followed by two hex digits at byte"},
      {"GET", "/v1/batches?last=1&last=2", auth, 400, "query parameter \\\"last\\\" given twice"},
      {"GET", "/v1/batches/1+2", auth, 404, "no batch 1+2"},
      {"GET", "/v1/batches/%zz", "", 401, "a bearer token is required"},
  };
  for (const auto& [method, target, headers, status, why] : cases) {
    SCOPED_TRACE(method + " " + target);
    RawConnection c(port());
    ASSERT_TRUE(c.Send(RequestHead(method, target, headers) + (method == "PUT" ? "evil" : "")));
    std::optional<RawReply> r = c.Read();
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_THAT(r->body, HasSubstr(why));
  }
  EXPECT_TRUE(Healthy());
}

TEST_F(HostileHttpTest, ApiAndDownloadAnswersSayNosniff) {
  PlayOneMatch();
  const std::string auth = "Authorization: Bearer " + daemon_.Endpoint().token + "\r\n";
  for (const std::string& target :
       std::vector<std::string>{"/v1/health", "/v1/batches", "/v1/batches/" + batch_, "/metrics",
                                "/v1/batches/999", "/v1/tasks/" + task_ + "/artifacts/game.rcg.gz",
                                "/v1/tasks/" + task_ + "/artifacts/game.rcg.gz?info=1",
                                "/v1/tasks/" + task_ + "/artifacts/none"}) {
    SCOPED_TRACE(target);
    RawConnection c(port());
    ASSERT_TRUE(c.Send(RequestHead("GET", target, auth)));
    std::optional<RawReply> r = c.Read();
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->Header("x-content-type-options"), "nosniff") << r->status;
  }
  RawConnection anonymous(port());  // a refusal too
  ASSERT_TRUE(anonymous.Send(RequestHead("GET", "/v1/batches")));
  std::optional<RawReply> r = anonymous.Read();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, 401);
  EXPECT_EQ(r->Header("x-content-type-options"), "nosniff");
}

TEST_F(HostileHttpTest, TheSessionCookieIsSecureOnlyBehindTls) {
  EXPECT_THAT(LogIn(), HasSubstr("kickoff_session="));
  auto code = api_.Call("POST", "/v1/ui/codes");
  ASSERT_TRUE(code.ok());
  RawConnection plain(port());
  ASSERT_TRUE(
      plain.Send(RequestHead("GET", "/ui/login?code=" + (*code)["code"].get<std::string>())));
  std::optional<RawReply> r = plain.Read();
  ASSERT_TRUE(r.has_value());
  EXPECT_THAT(r->Header("set-cookie"), Not(HasSubstr("Secure")));

  const std::string data = dir_.File("tls");
  Subprocess tls(
      {BinaryPath("kickoffd"), "--data", data, "--listen", "127.0.0.1:0", "--behind-tls"}, "",
      data + ".out", data + ".err");
  ASSERT_TRUE(WaitFor([&] { return std::filesystem::exists(data + "/kickoffd.addr"); }, 10s))
      << ReadFile(data + ".err");
  std::string addr, token;
  std::ifstream(data + "/kickoffd.addr") >> addr;
  std::ifstream(data + "/token") >> token;
  client::Endpoint e = *client::Endpoint::Parse(addr);
  e.token = token;
  client::ApiClient api(e);
  auto tls_code = api.Call("POST", "/v1/ui/codes");
  ASSERT_TRUE(tls_code.ok()) << tls_code.status().ToString();
  RawConnection c(e.port);
  ASSERT_TRUE(
      c.Send(RequestHead("GET", "/ui/login?code=" + (*tls_code)["code"].get<std::string>())));
  r = c.Read();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status, 303);
  const std::string set = r->Header("set-cookie");
  EXPECT_THAT(set, HasSubstr("; Secure"));
  EXPECT_THAT(set, HasSubstr("HttpOnly"));
  tls.Signal(SIGTERM);
  EXPECT_TRUE(tls.Wait(10s).has_value());
}

}  // namespace
}  // namespace kickoff::testing
