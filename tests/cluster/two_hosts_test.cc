// Two hosts on one machine (tests/support/netns.h): kickoffd in one network
// namespace, a worker in another, joined by a veth pair (iproute2). Nothing
// is shared but the link (the worker reaches kickoffd at 10.231.0.1 with the
// token; logs travel as uploads). A batch runs to its end; then the link is cut in the middle of
// matches and restored, once for less than a lease and once for more, and
// every batch still ends with exactly one result per match.
//
// Skips, saying why, where namespaces cannot be made (not root, no ip).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>

#include "tests/support/cluster.h"
#include "tests/support/netns.h"
#include "tests/support/subprocess.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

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
