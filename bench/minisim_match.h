// One full minisim match for benchmarks: minisim and two minisim-teams (from
// the directory of the running benchmark binary) on the first free port
// block at or after *port, writing logs into dir/logs. For the figures that
// need a match or a real 6000-cycle log.
#ifndef KICKOFF_BENCH_MINISIM_MATCH_H_
#define KICKOFF_BENCH_MINISIM_MATCH_H_

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sched.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace kickoff::bench {

inline std::string BinDir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().string();
}

// Where a match's processes run: cpu >= 0 binds them to that CPU; batch puts
// them under SCHED_BATCH, as the worker does for synch-mode matches.
struct Placement {
  int cpu = -1;
  bool batch = false;
};

inline pid_t Spawn(const std::vector<std::string>& argv, const std::string& out,
                   Placement where = {}) {
  pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    // A placement that does not take fails the match, and so the figure,
    // instead of measuring something else under its name.
    if (where.cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(where.cpu, &set);
      if (sched_setaffinity(0, sizeof set, &set) != 0) {
        _exit(126);
      }
    }
    if (where.batch) {
      sched_param param{};
      if (sched_setscheduler(0, SCHED_BATCH, &param) != 0) {
        _exit(126);
      }
    }
    int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> a;
    for (const auto& s : argv) {
      a.push_back(const_cast<char*>(s.c_str()));
    }
    a.push_back(nullptr);
    execv(a[0], a.data());
    _exit(127);
  }
  return pid;
}

inline bool UdpFree(int port) {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

// Plays CYRUS2018 (cyrus2018) against HELIOS2017 (helios2017) with the
// options of configs/servers/minisim.json; returns the wall seconds from
// starting the server to its exit, or a negative number when it failed.
inline double PlayMinisimMatch(const std::filesystem::path& dir, int* port, Placement where = {}) {
  const std::string bin = BinDir();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  while (!(UdpFree(*port) && UdpFree(*port + 1) && UdpFree(*port + 2))) {
    *port += 3;
  }
  const std::string p = std::to_string(*port);
  const std::string logs = (dir / "logs").string();
  std::vector<std::string> server = {bin + "/minisim",
                                     "server::port=" + p,
                                     "server::coach_port=" + std::to_string(*port + 1),
                                     "server::olcoach_port=" + std::to_string(*port + 2),
                                     "server::auto_mode=true",
                                     "server::synch_mode=true",
                                     "server::connect_wait=600",
                                     "server::kick_off_wait=20",
                                     "server::game_over_wait=1",
                                     "server::nr_extra_halfs=0",
                                     "server::penalty_shoot_outs=false",
                                     "server::game_log_dir='" + logs + "'",
                                     "server::text_log_dir='" + logs + "'",
                                     "player::random_seed=1",
                                     "CSVSaver::save=true",
                                     "CSVSaver::filename='" + (dir / "results.csv").string() + "'"};
  setenv("RCSS_CONF_DIR", (dir / "conf").c_str(), 1);
  auto start = std::chrono::steady_clock::now();
  pid_t s = Spawn(server, (dir / "server.out").string(), where);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  auto team = [&](const char* name, const char* style, const char* seed) {
    return Spawn({bin + "/minisim-team", "-h", "127.0.0.1", "-p", p, "-t", name, "--style", style,
                  "--seed", seed},
                 (dir / (std::string(name) + ".out")).string(), where);
  };
  pid_t l = team("CYRUS2018", "cyrus2018", "1");
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  pid_t r = team("HELIOS2017", "helios2017", "2");
  int st = 0;
  waitpid(s, &st, 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (pid_t pid : {l, r}) {
    kill(-pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
  return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? seconds : -1.0;
}

}  // namespace kickoff::bench

#endif  // KICKOFF_BENCH_MINISIM_MATCH_H_
