// minisim figure: the wall time of one full regulation match (6000 cycles,
// synch mode, two minisim-teams), from starting the server to its exit, with
// the options of configs/servers/minisim.json.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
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

#include "bench/headline.h"

namespace {

std::string BinDir() { return std::filesystem::read_symlink("/proc/self/exe").parent_path().string(); }

pid_t Spawn(const std::vector<std::string>& argv, const std::string& out) {
  pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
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

bool UdpFree(int port) {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

void FullMatch(benchmark::State& state) {
  const std::string bin = BinDir();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("kickoff-bench-match-" + std::to_string(getpid()));
  double seconds = 0;
  int port = 41000;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    while (!(UdpFree(port) && UdpFree(port + 1) && UdpFree(port + 2))) {
      port += 3;
    }
    const std::string logs = (dir / "logs").string();
    std::vector<std::string> server = {
        bin + "/minisim", "server::port=" + std::to_string(port),
        "server::coach_port=" + std::to_string(port + 1), "server::olcoach_port=" + std::to_string(port + 2),
        "server::auto_mode=true", "server::synch_mode=true", "server::connect_wait=600",
        "server::kick_off_wait=20", "server::game_over_wait=1", "server::nr_extra_halfs=0",
        "server::penalty_shoot_outs=false", "server::game_log_dir='" + logs + "'",
        "server::text_log_dir='" + logs + "'", "player::random_seed=1", "CSVSaver::save=true",
        "CSVSaver::filename='" + (dir / "results.csv").string() + "'"};
    setenv("RCSS_CONF_DIR", (dir / "conf").c_str(), 1);
    auto start = std::chrono::steady_clock::now();
    pid_t s = Spawn(server, (dir / "server.out").string());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    auto team = [&](const char* name, const char* style, const char* seed) {
      return Spawn({bin + "/minisim-team", "-h", "127.0.0.1", "-p", std::to_string(port), "-t", name, "--style",
                    style, "--seed", seed},
                   (dir / (std::string(name) + ".out")).string());
    };
    pid_t l = team("CYRUS2018", "cyrus2018", "1");
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    pid_t r = team("HELIOS2017", "helios2017", "2");
    int st = 0;
    waitpid(s, &st, 0);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (pid_t p : {l, r}) {
      kill(-p, SIGKILL);
      waitpid(p, nullptr, 0);
    }
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      state.SkipWithError("minisim failed");
      break;
    }
  }
  std::filesystem::remove_all(dir);
  state.counters["s"] = seconds / static_cast<double>(state.iterations());
}
BENCHMARK(FullMatch)->Name("minisim.full_match_wall")->Iterations(3)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
