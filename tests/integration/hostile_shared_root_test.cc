// Hostile files in the shared artifact root against a real kickoffd (issue
// 37, items 1-3): whoever can write the root (any worker host) must not get
// kickoffd to serve, hash or remove anything outside it, nor to block. Each
// recorded artifact is swapped, after its completion, for what an attacker
// would put there: a link to /etc/passwd, a linked attempt or batch
// directory, a hard link, a FIFO, a socket, a device node, a directory, or
// nothing. Every case was answered 200 with the other file, hung kickoffd's
// one I/O thread (FIFO), dropped the connection (directory) or answered 500
// (missing) before core/rooted_fs.h.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "client/api_client.h"
#include "core/sha256.h"
#include "tests/support/daemon.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

const std::string kBytes = "the recorded bytes of a game log";

// A leased match task of batch 1.
struct Leased {
  std::string id;
  std::string attempt;
  std::string rel(const std::string& name) const {
    return "b1/t" + id + "/" + attempt + "/" + name;
  }
};

class HostileSharedRootTest : public ::testing::Test {
 protected:
  HostileSharedRootTest() { Start(); }

  void Start() {
    daemon_.reset();
    daemon_ = std::make_unique<Daemon>(dir_.File("data"), 30, std::vector<std::string>{},
                                       std::vector<std::string>{"--artifact-root", root_});
    client::Endpoint e = daemon_->Endpoint();
    e.timeout = 10s;  // a hang fails the test instead of waiting a minute
    api_ = std::make_unique<client::ApiClient>(e);
  }
  void Submit(int rounds = 1) {
    ASSERT_TRUE(api_->Call("POST", "/v1/batches", DemoBody(rounds)).ok());
  }
  Leased Lease() {
    auto lease =
        api_->Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
    EXPECT_TRUE(lease.ok() && !(*lease)["tasks"].empty());
    const json t = (*lease)["tasks"][0];
    return {std::to_string(t["id"].get<int64_t>()), t["attempt_id"].get<std::string>()};
  }
  // Writes the log where the layout puts it and completes the task with it.
  Leased CompleteOne(const std::string& bytes = kBytes, const std::string& sha = "") {
    const Leased t = Lease();
    const std::string path = root_ + "/" + t.rel("game.rcg.gz");
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream(path, std::ios::binary) << bytes;
    const json a = {{"name", "game.rcg.gz"},
                    {"path", t.rel("game.rcg.gz")},
                    {"size", bytes.size()},
                    {"sha256", sha.empty() ? Sha256Hex(bytes) : sha}};
    auto r = api_->Call(
        "POST", "/v1/tasks/" + t.id + "/complete",
        json{{"attempt_id", t.attempt}, {"success", true}, {"shared_artifacts", json::array({a})}});
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return t;
  }
  std::string File(const Leased& t) const { return root_ + "/" + t.rel("game.rcg.gz"); }
  Result<client::HttpReply> Get(const Leased& t, const std::string& query = "") {
    return api_->Raw("GET", "/v1/tasks/" + t.id + "/artifacts/game.rcg.gz" + query);
  }
  json Info(const Leased& t) { return json::parse(Get(t, "?info=1")->body); }
  bool Healthy() {
    client::Endpoint e = daemon_->Endpoint(false);
    e.timeout = 2s;
    client::ApiClient anonymous(e);
    auto h = anonymous.Raw("GET", "/v1/health", "", false);
    return h.ok() && h->status == 200;
  }
  // The download is refused with `status` and why, never with the bytes of
  // what took the file's place, and kickoffd still answers.
  void ExpectRefused(const Leased& t, int status, const std::string& why) {
    auto r = Get(t);
    ASSERT_TRUE(r.ok()) << why << ": " << r.status().ToString();
    EXPECT_EQ(r->status, status) << why << ": " << r->body.substr(0, 200);
    EXPECT_THAT(r->body, HasSubstr(why));
    EXPECT_THAT(r->body, Not(HasSubstr("root:")));  // /etc/passwd's first line
    EXPECT_THAT(r->body, Not(HasSubstr(root_)));    // kickoffd's own paths
    EXPECT_TRUE(Healthy()) << why;
  }

  TempDir dir_;
  std::string root_ = dir_.File("shared");
  std::unique_ptr<Daemon> daemon_;
  std::unique_ptr<client::ApiClient> api_;
};

TEST_F(HostileSharedRootTest, ALinkOrAHardLinkInPlaceOfAVerifiedLogIsNeverServed) {
  Submit(3);
  const Leased t = CompleteOne();
  ASSERT_TRUE(WaitFor([&] { return Info(t)["verified"] == "digest"; }, 10s)) << Info(t).dump();
  ASSERT_EQ(Get(t)->body, kBytes);
  // The file swapped for a link to /etc/passwd.
  fs::rename(File(t), File(t) + ".real");
  fs::create_symlink("/etc/passwd", File(t));
  ExpectRefused(t, 409, "a symbolic link");
  EXPECT_EQ(Info(t)["verified"], "mismatch");  // recorded as damaged
  // Recorded once, refused for good, even when the file is put back.
  fs::remove(File(t));
  fs::rename(File(t) + ".real", File(t));
  ExpectRefused(t, 409, "no longer has its recorded sha256");

  // Another log: its attempt directory swapped for a link to a directory
  // that holds a file of the same name and size.
  const Leased u = CompleteOne();
  const std::string attempt_dir = fs::path(File(u)).parent_path();
  const std::string elsewhere = dir_.File("elsewhere");
  fs::create_directories(elsewhere);
  std::ofstream(elsewhere + "/game.rcg.gz", std::ios::binary) << std::string(kBytes.size(), 'x');
  fs::rename(attempt_dir, attempt_dir + ".real");
  fs::create_directory_symlink(elsewhere, attempt_dir);
  ExpectRefused(u, 409, "a symbolic link");

  // A third: a hard link of it elsewhere (the file could change through it).
  const Leased w = CompleteOne();
  fs::create_hard_link(File(w), dir_.File("hard"));
  ExpectRefused(w, 409, "a hard link");
}

TEST_F(HostileSharedRootTest, AFifoASocketADeviceOrADirectoryIsRefusedAtOnceAndNothingHangs) {
  Submit(3);
  std::vector<std::pair<std::string, std::function<void(const std::string&)>>> cases = {
      {"a FIFO", [](const std::string& p) { ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0); }},
      {"a directory", [](const std::string& p) { fs::create_directory(p); }},
      {"a socket",
       [](const std::string& p) {
         const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
         sockaddr_un addr{};
         addr.sun_family = AF_UNIX;
         ASSERT_LT(p.size(), sizeof addr.sun_path);
         std::copy(p.begin(), p.end(), addr.sun_path);
         ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
         ::close(s);  // the socket file stays
       }},
  };
  if (::geteuid() == 0) {
    cases.push_back({"a device node", [](const std::string& p) {
                       ASSERT_EQ(::mknod(p.c_str(), S_IFCHR | 0600, makedev(1, 3)), 0);
                     }});
  }
  for (const auto& [what, make] : cases) {
    const Leased t = CompleteOne();
    // Swapped once the verifier has hashed the file: what is refused is the
    // download's own check (a swap the verifier meets first is recorded
    // `mismatch` and answered as such, also right, but not this case).
    ASSERT_TRUE(WaitFor([&] { return Info(t)["verified"] == "digest"; }, 10s)) << Info(t).dump();
    fs::remove(File(t));
    make(File(t));
    ExpectRefused(t, 409, what);
  }
}

TEST_F(HostileSharedRootTest, ALogThatIsGoneIsA404SayingSo) {
  Submit(1);
  const Leased t = CompleteOne();
  fs::remove(File(t));
  ExpectRefused(t, 404, "is recorded, but its file is gone");
}

TEST_F(HostileSharedRootTest, ALinkedBatchDirectoryNeverLetsAReleaseRemoveWhatItPointsTo) {
  Submit(1);
  const Leased t = Lease();
  fs::create_directories(root_ + "/b1/t" + t.id + "/" + t.attempt);  // as its worker would
  // b1 now points to a directory outside the root that has a t<id>/.
  const std::string outside = dir_.File("outside");
  fs::create_directories(outside + "/t" + t.id + "/someone-else");
  std::ofstream(outside + "/t" + t.id + "/someone-else/keep") << "not kickoffd's";
  fs::rename(root_ + "/b1", root_ + "/b1.real");
  fs::create_directory_symlink(outside, root_ + "/b1");
  ASSERT_TRUE(
      api_->Call("POST", "/v1/tasks/" + t.id + "/release", json{{"attempt_id", t.attempt}}).ok());
  EXPECT_TRUE(fs::exists(outside + "/t" + t.id + "/someone-else/keep"));
  // Nor does the clean-up at a restart.
  Start();
  EXPECT_TRUE(fs::exists(outside + "/t" + t.id + "/someone-else/keep"));
  EXPECT_TRUE(fs::is_symlink(root_ + "/b1"));
}

// The verifier's queue at start holds what an earlier run recorded and did
// not hash: a FIFO there held its thread for ever, so that later artifacts
// stayed "size" (a wrong digest then served 200) and SIGTERM never ended
// the process.
TEST_F(HostileSharedRootTest, AFifoInTheVerifiersQueueNeitherHoldsItNorKeepsKickoffdFromExiting) {
  Submit(1);
  const Leased fifo = CompleteOne();
  const Leased wrong = CompleteOne(kBytes, Sha256Hex("another log of the same size"));
  ASSERT_TRUE(WaitFor([&] { return Info(wrong)["verified"] == "mismatch"; }, 10s));
  daemon_->proc().Signal(SIGTERM);
  ASSERT_TRUE(daemon_->proc().Wait(10s).has_value());
  // As if the run had stopped before hashing them: both "size" again, and
  // the first a FIFO now.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(dir_.File("data/kickoff.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE artifacts SET verified = 'size'", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  fs::remove(File(fifo));
  ASSERT_EQ(::mkfifo(File(fifo).c_str(), 0600), 0);
  Start();
  ASSERT_TRUE(WaitFor([&] { return Info(wrong)["verified"] == "mismatch"; }, 10s))
      << Info(wrong).dump();
  EXPECT_EQ(Info(fifo)["verified"], "mismatch");
  ExpectRefused(wrong, 409, "no longer has its recorded sha256");
  EXPECT_TRUE(Healthy());
  daemon_->proc().Signal(SIGTERM);
  EXPECT_TRUE(daemon_->proc().Wait(10s).has_value()) << "kickoffd did not exit on SIGTERM";
}

}  // namespace
}  // namespace kickoff::testing
