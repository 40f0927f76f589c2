#include "tests/support/netns.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/subprocess.h"

namespace kickoff::testing {

TwoHosts::TwoHosts() {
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
      why_ = "`" + nlohmann::json(cmd).dump() + "` failed: " + r.err;
      return;
    }
  }
  ok_ = true;
}

TwoHosts::~TwoHosts() {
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

std::vector<std::string> TwoHosts::OnWorkerHost() const {
  return {FindProgram("ip"), "netns", "exec", b_};
}

void TwoHosts::Cut() {
  EXPECT_EQ(RunCommand({"ip", "-n", a_, "link", "set", veth_a_, "down"}).code, 0);
}

void TwoHosts::Restore() {
  EXPECT_EQ(RunCommand({"ip", "-n", a_, "link", "set", veth_a_, "up"}).code, 0);
}

InNetns::InNetns(const std::string& name) {
  const std::string self = "/proc/self/task/" + std::to_string(::syscall(SYS_gettid)) + "/ns/net";
  old_ = ::open(self.c_str(), O_RDONLY | O_CLOEXEC);
  const int fd = ::open(("/run/netns/" + name).c_str(), O_RDONLY | O_CLOEXEC);
  ok_ = old_ >= 0 && fd >= 0 && ::setns(fd, CLONE_NEWNET) == 0;
  if (fd >= 0) {
    ::close(fd);
  }
}

InNetns::~InNetns() {
  if (old_ >= 0) {
    EXPECT_EQ(::setns(old_, CLONE_NEWNET), 0);
    ::close(old_);
  }
}

}  // namespace kickoff::testing
