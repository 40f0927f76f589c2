// Two hosts on one machine for tests: two network namespaces joined by a
// veth pair (iproute2), 10.231.0.1 on the first (the coordinator's host)
// and 10.231.0.2 on the second. Both go, with whatever still runs in them,
// when TwoHosts dies. InNetns puts the calling thread (and the processes it
// starts) in one of them for its lifetime. Needs root; ok() says whether
// they could be made and why() why not. Tests only.
#ifndef KICKOFF_TESTS_SUPPORT_NETNS_H_
#define KICKOFF_TESTS_SUPPORT_NETNS_H_

#include <string>
#include <vector>

namespace kickoff::testing {

inline constexpr const char* kCoordinatorAddress = "10.231.0.1";
inline constexpr const char* kWorkerAddress = "10.231.0.2";

class TwoHosts {
 public:
  TwoHosts();
  ~TwoHosts();
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }
  const std::string& coordinator_host() const { return a_; }
  const std::string& worker_host() const { return b_; }
  // A command prefix that runs a program on the worker's host.
  std::vector<std::string> OnWorkerHost() const;

  // The coordinator's end of the link goes down: its packets go nowhere, the
  // worker's side sees silence (no carrier), as with a pulled cable.
  void Cut();
  void Restore();

 private:
  std::string a_, b_, veth_a_, veth_b_;
  bool made_ = false, ok_ = false;
  std::string why_;
};

// This thread's network namespace while it lives (sockets this thread opens,
// and processes it starts, are in it); the previous one afterwards.
class InNetns {
 public:
  explicit InNetns(const std::string& name);
  ~InNetns();
  InNetns(const InNetns&) = delete;
  InNetns& operator=(const InNetns&) = delete;
  bool ok() const { return ok_; }

 private:
  int old_ = -1;
  bool ok_ = false;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_NETNS_H_
