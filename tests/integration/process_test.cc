// PosixLauncher with real processes: the contract of worker/process.h (exit
// and signal, the whole tree's CPU time, its own group, stdin from
// /dev/null, no inherited descriptor, failures named with their stage), and
// what Boost.Process v2 in Boost 1.81 does not do by itself (docs/reliability.md,
// "Processes").
#include "worker/process.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/process/v2/posix/default_launcher.hpp>
#include <boost/process/v2/process.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/support/temp_dir.h"

namespace kickoff::worker {
namespace {

using kickoff::testing::TempDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ProcessExit WaitFor(Process& p) {
  for (int i = 0; i < 10000; ++i) {
    if (auto e = p.Poll()) {
      return *e;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ADD_FAILURE() << "process " << p.pid() << " did not exit within 20 s";
  p.SignalGroup(SIGKILL);
  return {};
}

// The zombie children of this process (started and never waited for).
int ZombieChildren() {
  int zombies = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line) || line.rfind(')') == std::string::npos) {
      continue;
    }
    std::istringstream rest(line.substr(line.rfind(')') + 1));
    char state = 0;
    int ppid = 0;
    rest >> state >> ppid;
    zombies += state == 'Z' && ppid == ::getpid();
  }
  return zombies;
}

// An exit handler that leaves a mark when a forked copy of this test runs it.
pid_t g_test_pid = 0;
std::string* g_exit_mark = nullptr;
void MarkExitInAChild() {
  if (g_exit_mark != nullptr && ::getpid() != g_test_pid) {
    std::ofstream(*g_exit_mark) << "exit handlers ran in pid " << ::getpid() << "\n";
  }
}
void InstallExitMark(const std::string& path) {
  static bool installed = false;
  g_test_pid = ::getpid();
  delete g_exit_mark;
  g_exit_mark = new std::string(path);
  if (!installed) {
    std::atexit(MarkExitInAChild);
    installed = true;
  }
}

class ProcessTest : public ::testing::Test {
 protected:
  ProcessSpec Shell(const std::string& script) {
    ProcessSpec spec;
    spec.argv = {"/bin/sh", "-c", script};
    spec.stdout_path = dir_.File("out");
    spec.stderr_path = dir_.File("err");
    return spec;
  }

  TempDir dir_;
  PosixLauncher launcher_{""};
};

TEST_F(ProcessTest, ExitCodesAndSignalsAreTheCommands) {
  auto exits = launcher_.Launch(Shell("exit 3"));
  ASSERT_TRUE(exits.ok()) << exits.status().ToString();
  ProcessExit e = WaitFor(**exits);
  EXPECT_TRUE(e.exited);
  EXPECT_EQ(e.code, 3);

  auto killed = launcher_.Launch(Shell("kill -SEGV $$"));
  ASSERT_TRUE(killed.ok()) << killed.status().ToString();
  e = WaitFor(**killed);
  EXPECT_FALSE(e.exited);
  EXPECT_EQ(e.signal, SIGSEGV);
  EXPECT_EQ(e.ToString(), "signal 11 (Segmentation fault)");
}

TEST_F(ProcessTest, TheExitComesWithTheWholeTreeAndItsCpuTime) {
  // The command exits at once; what it left running counts to 150000 (about
  // 0.35 CPU-s here, however busy the machine) and then leaves a mark.
  const std::string mark = dir_.File("mark");
  auto p = launcher_.Launch(
      Shell("(i=0; while [ $i -lt 150000 ]; do i=$((i+1)); done; touch " + mark + ") & exit 0"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  ProcessExit e = WaitFor(**p);
  EXPECT_TRUE(std::filesystem::exists(mark));  // the exit came after the whole tree
  EXPECT_TRUE(e.exited);
  EXPECT_EQ(e.code, 0);
  EXPECT_GE(e.user_seconds + e.system_seconds, 0.1);
  EXPECT_FALSE((*p)->GroupAlive());
}

TEST_F(ProcessTest, OutputGoesToItsFiles) {
  auto p = launcher_.Launch(Shell("echo to-stdout; echo to-stderr >&2"));
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_TRUE(WaitFor(**p).exited);
  EXPECT_EQ(Slurp(dir_.File("out")), "to-stdout\n");
  EXPECT_EQ(Slurp(dir_.File("err")), "to-stderr\n");
}

TEST_F(ProcessTest, ItsOwnGroupStdinFromDevNullAndNoDescriptorOfTheWorker) {
  const int leaked = ::open("/dev/null", O_RDONLY);  // inheritable: must not reach the child
  ASSERT_GE(leaked, 3);
  ProcessSpec spec;
  spec.argv = {"sleep", "5"};
  spec.stdout_path = dir_.File("out");
  auto p = launcher_.Launch(spec);
  ::close(leaked);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  pid_t sleeper = -1;  // the command, beside its holder
  for (int i = 0; i < 500 && sleeper < 0; ++i) {
    for (pid_t member : GroupMembers((*p)->pid())) {
      if (member != (*p)->pid() && !(*p)->Executables().empty()) {
        sleeper = member;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_GT(sleeper, 0);
  EXPECT_EQ(::getpgid(sleeper), (*p)->pid());
  const std::string fd_dir = "/proc/" + std::to_string(sleeper) + "/fd";
  std::set<std::string> fds;
  for (const auto& e : std::filesystem::directory_iterator(fd_dir)) {
    fds.insert(e.path().filename().string());
  }
  EXPECT_THAT(fds, ElementsAre("0", "1", "2"));
  EXPECT_EQ(std::filesystem::read_symlink(fd_dir + "/0"), "/dev/null");
  EXPECT_EQ(std::filesystem::read_symlink(fd_dir + "/1"), dir_.File("out"));
  TerminateGroups({p->get()}, std::chrono::milliseconds(500));
}

TEST_F(ProcessTest, TheHolderIsNotAmongTheGroupsExecutables) {
  ProcessSpec spec;
  spec.argv = {"sleep", "5"};
  auto p = launcher_.Launch(spec);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  std::set<std::string> exes;
  for (int i = 0; i < 500 && exes.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    exes = (*p)->Executables();
  }
  EXPECT_THAT(exes, ElementsAre(std::filesystem::canonical("/bin/sleep").string()));
  EXPECT_EQ(std::filesystem::canonical("/proc/" + std::to_string((*p)->pid()) + "/exe"),
            std::filesystem::canonical(HolderPath()));
  TerminateGroups({p->get()}, std::chrono::milliseconds(500));
  EXPECT_FALSE((*p)->GroupAlive());
}

TEST_F(ProcessTest, ACommandThatCannotBeExecutedIsNamedWithItsError) {
  const std::string script = dir_.File("no-interpreter.sh");
  std::ofstream(script) << "#!/nonexistent/interpreter\n";
  std::filesystem::permissions(script, std::filesystem::perms::owner_all);
  ProcessSpec spec;
  spec.argv = {script};
  const int zombies = ZombieChildren();
  auto p = launcher_.Launch(spec);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(),
              HasSubstr("executing " + script + ": No such file or directory"));
  EXPECT_EQ(ZombieChildren(), zombies);
}

// v2's child, when an initialiser fails, would run exit(): here it ends with
// _exit (ChildSetup::on_exec_error), and Launch waits for it.
TEST_F(ProcessTest, AChildWhoseSetUpFailsRunsNoExitHandlerAndIsWaitedFor) {
  InstallExitMark(dir_.File("exit-mark"));
  ProcessSpec spec = Shell("exit 0");
  spec.cpus = {1000};  // no such CPU: sched_setaffinity fails in the child
  const int zombies = ZombieChildren();
  auto p = launcher_.Launch(spec);
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("binding to its CPUs /bin/sh: Invalid argument"));
  EXPECT_FALSE(std::filesystem::exists(dir_.File("exit-mark")));
  EXPECT_EQ(ZombieChildren(), zombies);
  InstallExitMark("");
}

// What the test above guards against, shown on v2 itself: with an
// initialiser that fails, Boost 1.81's default_launcher runs the exit
// handlers in the child and leaves it unwaited. Should a later Boost fix
// either, this test fails, and ChildSetup can drop its workaround.
struct FailsInTheChild {
  boost::process::v2::error_code on_exec_setup(boost::process::v2::posix::default_launcher&,
                                               const boost::process::v2::filesystem::path&,
                                               const char* const*) {
    errno = EPERM;
    return {EPERM, boost::process::v2::system_category()};
  }
};

TEST_F(ProcessTest, BoostProcessV2AloneRunsExitHandlersInAFailedChildAndLeavesItUnwaited) {
  InstallExitMark(dir_.File("exit-mark"));
  const int zombies = ZombieChildren();
  boost::asio::io_context io;
  boost::process::v2::posix::default_launcher launcher;
  boost::process::v2::error_code ec;
  auto proc = launcher(io.get_executor(), ec, boost::process::v2::filesystem::path("/bin/true"),
                       std::vector<std::string>{}, FailsInTheChild{});
  EXPECT_EQ(ec.value(), EPERM);
  ASSERT_GT(launcher.pid, 0);
  for (int i = 0; i < 2500 && ZombieChildren() == zombies; ++i) {  // the child has ended
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(ZombieChildren(), zombies + 1);  // and nobody waited for it
  EXPECT_THAT(Slurp(dir_.File("exit-mark")),
              HasSubstr("exit handlers ran in pid " + std::to_string(launcher.pid)));
  EXPECT_EQ(::waitpid(launcher.pid, nullptr, 0), launcher.pid);
  InstallExitMark("");
}

// Boost 1.81's descriptor sweep closes only what lies above the highest
// descriptor it keeps (close_handles.ipp compares each kept descriptor with
// itself, not with the next): one below it reaches the child. So ChildSetup
// sweeps the descriptors itself.
TEST_F(ProcessTest, BoostProcessV2AloneLeavesOpenWhatLiesBelowTheHighestKeptDescriptor) {
  const int low = ::open("/dev/null", O_RDONLY);  // inheritable, below the kept one
  const int kept = ::fcntl(low, F_DUPFD, 100);
  ASSERT_GE(low, 3);
  ASSERT_GE(kept, 100);
  boost::asio::io_context io;
  boost::process::v2::posix::default_launcher launcher;
  launcher.fd_whitelist.push_back(kept);
  auto proc = launcher(io, boost::process::v2::filesystem::path("/bin/sleep"),
                       std::vector<std::string>{"5"});
  const std::string fd_dir = "/proc/" + std::to_string(proc.id()) + "/fd/";
  EXPECT_TRUE(std::filesystem::exists(fd_dir + std::to_string(low)));
  EXPECT_TRUE(std::filesystem::exists(fd_dir + std::to_string(kept)));
  ::close(low);
  ::close(kept);
  proc.terminate();
}

}  // namespace
}  // namespace kickoff::worker
