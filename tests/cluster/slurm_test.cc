// Workers under Slurm: a one-node Slurm cluster on loopback (munged,
// slurmctld and slurmd from Debian's slurm-wlm and munge packages, with a
// slurm.conf written here), scripts/slurm/kickoff-workers.sbatch submitted as
// a job array against a kickoffd on loopback; then scancel in the middle of a
// batch, and a plain worker finishes it.
//
// Skips, saying why, only where Slurm cannot start (not root, the programs
// missing, a daemon that does not come up).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using namespace std::chrono_literals;

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
    s.pop_back();
  }
  return s;
}

std::string TailOf(const std::string& path, size_t n = 1500) {
  const std::string s = ReadFile(path);
  return s.size() > n ? s.substr(s.size() - n) : s;
}

// munged, slurmctld and slurmd in a directory of their own. Everything it
// started, jobs included, is gone when it dies.
class SlurmCluster {
 public:
  // Long on purpose (about 80 lines): the configuration files and the three
  // daemons, in the order Slurm needs them.
  SlurmCluster() {
    if (::geteuid() != 0) {
      why_ = "slurmd has to run as root to start jobs, and this test runs as uid " +
             std::to_string(::geteuid());
      return;
    }
    for (const char* p :
         {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo"}) {
      if (FindProgram(p).empty()) {
        why_ = std::string(p) +
               " is not installed (scripts/install-deps.sh installs slurm-wlm and munge)";
        return;
      }
    }
    conf_ = dir_.File("slurm.conf");
    for (const char* d : {"munge", "state", "spool", "log"}) {
      fs::create_directories(dir_.File(d));
    }
    fs::permissions(dir_.File("munge"), fs::perms::owner_all);
    std::string key(1024, '\0');
    std::random_device rd;
    for (char& c : key) {
      c = static_cast<char>(rd());
    }
    dir_.Write("munge/munge.key", key);
    fs::permissions(dir_.File("munge/munge.key"), fs::perms::owner_read);
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    std::string short_host(host);
    short_host = short_host.substr(0, short_host.find('.'));
    const int ctld_port = FreeTcpPort();
    int slurmd_port = FreeTcpPort();
    while (slurmd_port == ctld_port) {
      slurmd_port = FreeTcpPort();
    }
    const unsigned cpus = std::max(1u, std::thread::hardware_concurrency());
    std::ofstream(conf_) << "ClusterName=kickofftest\n"
                         << "SlurmctldHost=" << short_host << "(127.0.0.1)\n"
                         << "SlurmctldPort=" << ctld_port << "\n"
                         << "SlurmdPort=" << slurmd_port << "\n"
                         << "SlurmUser=root\nSlurmdUser=root\n"
                         << "AuthType=auth/munge\nCredType=cred/munge\n"
                         << "AuthInfo=socket=" << dir_.File("munge/socket") << "\n"
                         << "StateSaveLocation=" << dir_.File("state") << "\n"
                         << "SlurmdSpoolDir=" << dir_.File("spool") << "\n"
                         << "SlurmctldPidFile=" << dir_.File("slurmctld.pid") << "\n"
                         << "SlurmdPidFile=" << dir_.File("slurmd.pid") << "\n"
                         << "SlurmctldLogFile=" << dir_.File("log/slurmctld.log") << "\n"
                         << "SlurmdLogFile=" << dir_.File("log/slurmd.log") << "\n"
                         << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
                         << "JobAcctGatherType=jobacct_gather/none\n"
                         << "AccountingStorageType=accounting_storage/none\n"
                         << "SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
                         << "MpiDefault=none\nSwitchType=switch/none\nReturnToService=2\n"
                         << "SchedulerType=sched/backfill\nKillWait=10\n"
                         << "NodeName=kickoffnode NodeAddr=127.0.0.1 CPUs=" << cpus
                         << " State=UNKNOWN\n"
                         << "PartitionName=test Nodes=kickoffnode Default=YES MaxTime=INFINITE "
                            "State=UP\n";
    env_ = {{"SLURM_CONF", conf_}};
    munged_ = Start(
        {"munged", "-F", "-f", "--socket=" + dir_.File("munge/socket"),
         "--key-file=" + dir_.File("munge/munge.key"), "--log-file=" + dir_.File("log/munged.log"),
         "--pid-file=" + dir_.File("munge/munged.pid"), "--seed-file=" + dir_.File("munge/seed")},
        "munged");
    if (!WaitFor([&] { return fs::exists(dir_.File("munge/socket")); }, 10s)) {
      why_ = "munged did not start: " + TailOf(dir_.File("log/munged.err"));
      return;
    }
    slurmctld_ = Start({"slurmctld", "-D", "-c", "-f", conf_}, "slurmctld");
    slurmd_ = Start({"slurmd", "-D", "-N", "kickoffnode", "-f", conf_}, "slurmd");
    const bool idle = WaitFor(
        [&] {
          return Trim(Run({"sinfo", "-h", "-o", "%T", "-n", "kickoffnode"}).out) == "idle";
        },
        30s);
    if (!idle) {
      why_ = "the node did not become idle; slurmctld: " + TailOf(dir_.File("log/slurmctld.log")) +
             "\nslurmd: " + TailOf(dir_.File("log/slurmd.log"));
      return;
    }
    ok_ = true;
  }

  ~SlurmCluster() {
    if (slurmctld_ != nullptr) {
      Run({"scancel", "--full", "--user", "root"});
      WaitFor([&] { return Trim(Run({"squeue", "-h"}).out).empty(); }, 20s);
    }
    for (Subprocess* p : {slurmd_.get(), slurmctld_.get(), munged_.get()}) {
      if (p != nullptr) {
        p->Signal(SIGTERM);
        p->Wait(5s);
      }
    }
    slurmd_.reset();
    slurmctld_.reset();
    munged_.reset();
    // slurmstepd and whatever a job left: they all carry the configuration's path.
    for (int i = 0; i < 50; ++i) {
      const std::vector<pid_t> left = ProcessesMentioning(conf_.empty() ? "\x01" : conf_);
      if (left.empty()) {
        break;
      }
      for (pid_t p : left) {
        ::kill(p, SIGKILL);
      }
      std::this_thread::sleep_for(100ms);
    }
  }

  bool ok() const { return ok_; }
  const std::string& why() const { return why_; }
  const TempDir& dir() const { return dir_; }

  // A Slurm command against this cluster, with extra environment.
  CommandOutput Run(const std::vector<std::string>& argv,
                    std::map<std::string, std::string> env = {}) const {
    env.insert(env_.begin(), env_.end());
    return RunCommand(argv, env, 30s);
  }

 private:
  std::unique_ptr<Subprocess> Start(std::vector<std::string> argv, const std::string& name) {
    argv[0] = FindProgram(argv[0]);
    return std::make_unique<Subprocess>(argv, dir_.path(), dir_.File("log/" + name + ".out"),
                                        dir_.File("log/" + name + ".err"), env_);
  }

  TempDir dir_;
  std::string conf_;
  std::map<std::string, std::string> env_;
  std::unique_ptr<Subprocess> munged_, slurmctld_, slurmd_;
  bool ok_ = false;
  std::string why_;
};

TEST(SlurmTest, AJobArrayOfWorkersRunsABatchAndScancelGivesItsLeasesBack) {
  SlurmCluster slurm;
  if (!slurm.ok()) {
    std::cout << "slurm: cannot start a one-node cluster here: " << slurm.why() << std::endl;
    GTEST_SKIP() << "Slurm cannot start here: " << slurm.why();
  }
  Cluster c(60);  // leases of 60 s: only a release gives one back within the test
  const std::string work = c.dir().File("slurm-work");
  const std::map<std::string, std::string> job_env = {
      {"KICKOFF_URL", c.url()},
      {"KICKOFF_TOKEN_FILE", c.token_file()},
      {"KICKOFF_WORKER", BinaryPath("kickoff-worker")},
      {"KICKOFF_WORK_DIR", work},
      {"KICKOFF_WORKER_ARGS", "--ports " + std::to_string(c.port_first()) + " --ports-end " +
                                  std::to_string(c.port_first() + 400) + " --min-free-mb 64"}};
  // Two array tasks of one CPU each: two workers of one slot on the node.
  const CommandOutput sb = slurm.Run({"sbatch", "--parsable", "--array=0-1", "--cpus-per-task=1",
                                      "--output=" + slurm.dir().File("job-%A_%a.out"),
                                      SourcePath("scripts/slurm/kickoff-workers.sbatch")},
                                     job_env);
  ASSERT_EQ(sb.code, 0) << sb.err;
  const std::string job = Trim(sb.out);
  std::cout << "slurm: job array " << job << std::endl;

  const int64_t first = c.Submit(5, 50, json::object(), 1);  // 10 short matches
  ASSERT_TRUE(c.WaitFinished(first, 120s)) << c.Show(first).dump() << "\n"
                                           << ReadFile(slurm.dir().File("job-" + job + "_0.out"));
  json results = c.Results(first);
  ExpectOneCompletedResultPerMatch(results, 10);
  std::set<std::string> workers;
  for (const json& m : results["matches"]) {
    workers.insert(m.value("worker", ""));
    EXPECT_THAT(m.value("worker", ""), StartsWith("slurm-" + job + "_")) << m.dump();
  }
  std::cout << "slurm: the first batch was played by " << json(workers).dump() << std::endl;

  // A second batch, cancelled under its feet.
  const int64_t second = c.Submit(5, 300, json::object(), 1);  // 10 full-length matches
  ASSERT_TRUE(WaitFor([&] { return Cluster::MatchProcessesUnder(work) >= 3; }, 30s));
  std::this_thread::sleep_for(500ms);
  json show = c.Show(second);
  EXPECT_GE(show["tasks"]["match"]["leased"].get<int>(), 1) << show.dump();
  const auto cancelled_at = std::chrono::steady_clock::now();
  const CommandOutput sc = slurm.Run({"scancel", job});
  ASSERT_EQ(sc.code, 0) << sc.err;
  ASSERT_TRUE(WaitFor(
      [&] {
        return Trim(slurm.Run({"squeue", "-h"}).out).empty();
      },
      30s))
      << slurm.Run({"squeue"}).out;
  // Given back, not expired: well within the 60 s lease.
  ASSERT_TRUE(WaitFor([&] { return c.Show(second)["tasks"]["match"]["leased"] == 0; }, 10s))
      << c.Show(second).dump();
  EXPECT_LT(std::chrono::steady_clock::now() - cancelled_at, 30s);
  EXPECT_EQ(Cluster::MatchProcessesUnder(work), 0);
  const std::string job_log = ReadFile(slurm.dir().File("job-" + job + "_0.out")) +
                              ReadFile(slurm.dir().File("job-" + job + "_1.out"));
  EXPECT_THAT(job_log, HasSubstr("cancelling running tasks and giving their leases back"));
  EXPECT_THAT(job_log, HasSubstr("lease given back"));

  c.StartWorker("plain", 2);
  ASSERT_TRUE(c.WaitFinished(second, 180s)) << c.Show(second).dump();
  results = c.Results(second);
  ExpectOneCompletedResultPerMatch(results, 10);
  int by_plain = 0;
  for (const json& m : results["matches"]) {
    by_plain += m.value("worker", "") == "plain" ? 1 : 0;
  }
  EXPECT_GE(by_plain, 1);
}

}  // namespace
}  // namespace kickoff::testing
