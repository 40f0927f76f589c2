// Two hosts on one machine: kickoffd in one network namespace, a worker in
// another, joined by a veth pair (iproute2). Nothing is shared but the link
// (the worker reaches kickoffd at 10.231.0.1 with the token; logs travel as
// uploads). A batch runs to its end; then the link is cut in the middle of
// matches and restored, once for less than a lease and once for more, and
// every batch still ends with exactly one result per match.
//
// Skips, saying why, where namespaces cannot be made (not root, no ip).
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

constexpr const char* kCoordinatorAddress = "10.231.0.1";
constexpr const char* kWorkerAddress = "10.231.0.2";

// Two network namespaces and the veth pair between them; both go (with
// whatever still runs in them) when it dies.
class TwoHosts {
 public:
  TwoHosts() {
    const std::string id = std::to_string(getpid());
    a_ = "kickoff-a-" + id;
    b_ = "kickoff-b-" + id;
    veth_a_ = "kka" + id;
    veth_b_ = "kkb" + id;
    if (::geteuid() != 0) {
      why_ = "network namespaces need root; this test runs as uid " + std::to_string(::geteuid());
      return;
    }
    if (FindProgram("ip").empty()) {
      why_ = "ip (iproute2) is not installed";
      return;
    }
    for (const std::vector<std::string>& cmd : std::vector<std::vector<std::string>>{
             {"ip", "netns", "add", a_},
             {"ip", "netns", "add", b_},
             {"ip", "link", "add", veth_a_, "type", "veth", "peer", "name", veth_b_},
             {"ip", "link", "set", veth_a_, "netns", a_},
             {"ip", "link", "set", veth_b_, "netns", b_},
             {"ip", "-n", a_, "addr", "add", std::string(kCoordinatorAddress) + "/24", "dev",
              veth_a_},
             {"ip", "-n", b_, "addr", "add", std::string(kWorkerAddress) + "/24", "dev", veth_b_},
             {"ip", "-n", a_, "link", "set", "lo", "up"},
             {"ip", "-n", b_, "link", "set", "lo", "up"},
             {"ip", "-n", a_, "link", "set", veth_a_, "up"},
             {"ip", "-n", b_, "link", "set", veth_b_, "up"}}) {
      made_ = true;
      const CommandOutput r = RunCommand(cmd);
      if (r.code != 0) {
        why_ = "`" + json(cmd).dump() + "` failed: " + r.err;
        return;
      }
    }
    ok_ = true;
  }
  ~TwoHosts() {
    if (!made_) {
      return;
    }
    for (const std::string& ns : {a_, b_}) {
      const CommandOutput pids = RunCommand({"ip", "netns", "pids", ns});
      std::istringstream in(pids.out);
      for (pid_t p; in >> p;) {
        ::kill(p, SIGKILL);
      }
      RunCommand({"ip", "netns", "del", ns});  // the veth pair goes with them
    }
  }
  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }
  const std::string& coordinator_host() const { return a_; }
  std::vector<std::string> OnWorkerHost() const { return {FindProgram("ip"), "netns", "exec", b_}; }

  // The coordinator's end of the link goes down: its packets go nowhere, the
  // worker's side sees silence (no carrier), as with a pulled cable.
  void Cut() { EXPECT_EQ(RunCommand({"ip", "-n", a_, "link", "set", veth_a_, "down"}).code, 0); }
  void Restore() { EXPECT_EQ(RunCommand({"ip", "-n", a_, "link", "set", veth_a_, "up"}).code, 0); }

 private:
  std::string a_, b_, veth_a_, veth_b_;
  bool made_ = false, ok_ = false;
  std::string why_;
};

// This thread's network namespace while it lives (sockets this thread opens,
// and processes it starts, are in it); the previous one afterwards.
class InNetns {
 public:
  explicit InNetns(const std::string& name) {
    const std::string self = "/proc/self/task/" + std::to_string(::syscall(SYS_gettid)) + "/ns/net";
    old_ = ::open(self.c_str(), O_RDONLY | O_CLOEXEC);
    const int fd = ::open(("/run/netns/" + name).c_str(), O_RDONLY | O_CLOEXEC);
    ok_ = old_ >= 0 && fd >= 0 && ::setns(fd, CLONE_NEWNET) == 0;
    if (fd >= 0) {
      ::close(fd);
    }
  }
  ~InNetns() {
    if (old_ >= 0) {
      EXPECT_EQ(::setns(old_, CLONE_NEWNET), 0);
      ::close(old_);
    }
  }
  bool ok() const { return ok_; }

 private:
  int old_ = -1;
  bool ok_ = false;
};

// Cuts the link once a match of the batch is under way, for `down`.
void CutMidMatch(TwoHosts& hosts, Cluster& c, int64_t batch, std::chrono::seconds down) {
  ASSERT_TRUE(
      WaitFor([&] { return Cluster::MatchProcessesUnder(c.dir().File("work")) >= 3; }, 30s));
  std::this_thread::sleep_for(1s);
  std::cout << "two hosts: link cut for " << down.count() << " s with "
            << c.Show(batch)["tasks"]["match"].dump() << std::endl;
  hosts.Cut();
  std::this_thread::sleep_for(down);
  hosts.Restore();
  std::cout << "two hosts: link restored" << std::endl;
}

TEST(TwoHostsTest, AWorkerOnAnotherHostSurvivesTheLinkGoingDown) {
  TwoHosts hosts;
  if (!hosts.ok()) {
    std::cout << "two hosts: cannot make network namespaces here: " << hosts.why() << std::endl;
    GTEST_SKIP() << "cannot make network namespaces here: " << hosts.why();
  }
  InNetns on_coordinator_host(hosts.coordinator_host());
  ASSERT_TRUE(on_coordinator_host.ok());
  // kickoffd starts from this thread, so in the coordinator's namespace,
  // listening on the link's address with a token.
  Cluster c(20, {}, kCoordinatorAddress);
  ASSERT_THAT(c.url(), ::testing::HasSubstr(kCoordinatorAddress));
  c.StartWorker("remote", 2, "", {"--http-timeout", "2"}, hosts.OnWorkerHost());
  auto worker_log = [&] {
    const std::string log =
        ReadFile(c.dir().File("remote.out")) + ReadFile(c.dir().File("remote.err"));
    return log.size() > 6000 ? log.substr(log.size() - 6000) : log;
  };

  // A batch to its end over the link.
  const int64_t first = c.Submit(2, 50, json::object(), 1);  // 4 short matches
  ASSERT_TRUE(c.WaitFinished(first, 120s)) << c.Show(first).dump();
  ExpectOneCompletedResultPerMatch(c.Results(first), 4);

  // Down for 8 s, less than the 20 s lease: calls time out and are tried
  // again, nothing is played twice.
  const int64_t second = c.Submit(2, 300, json::object(), 1);  // 4 full-length matches
  CutMidMatch(hosts, c, second, 8s);
  ASSERT_TRUE(c.WaitFinished(second, 180s)) << c.Show(second)["tasks"].dump() << "\n"
                                            << worker_log();
  json results = c.Results(second);
  ExpectOneCompletedResultPerMatch(results, 4);
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["attempts"], 1) << m.dump();
    EXPECT_EQ(m["worker"], "remote") << m.dump();
  }

  // Down for 30 s, more than the lease: kickoffd takes the matches back, the
  // worker learns it once the link is back and plays them again.
  const int64_t third = c.Submit(2, 300, json::object(), 1);
  CutMidMatch(hosts, c, third, 30s);
  ASSERT_TRUE(c.WaitFinished(third, 240s)) << c.Show(third)["tasks"].dump() << "\n" << worker_log();
  results = c.Results(third);
  ExpectOneCompletedResultPerMatch(results, 4);
  int again = 0;
  for (const json& m : results["matches"]) {
    again += m["attempts"].get<int>() > 1 ? 1 : 0;
  }
  EXPECT_GE(again, 1) << results.dump();
  const std::string log =
      ReadFile(c.dir().File("remote.out")) + ReadFile(c.dir().File("remote.err"));
  // It learns through a refused heartbeat, or, when its matches ended while
  // the link was down, through its refused uploads and completions.
  EXPECT_THAT(log, ::testing::AnyOf(::testing::HasSubstr("is no longer ours"),
                                    ::testing::HasSubstr("stale attempt")));
  // What the worker went through, for the record.
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    std::cout << "two hosts: worker: " << line << std::endl;
  }
  EXPECT_EQ(Cluster::MatchProcessesUnder(c.dir().File("work")), 0);
}

}  // namespace
}  // namespace kickoff::testing
