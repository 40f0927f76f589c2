// kickoff-worker: runs tasks leased from a coordinator. Thin: flags, the
// group reaper (before any thread), signals, the loop.
#include <pthread.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <thread>

#include "core/token_file.h"
#include "worker/worker_loop.h"

int main(int argc, char** argv) {
  CLI::App app{"kickoff-worker: runs matches for a kickoff coordinator"};
  std::string url;
  std::string token_file;
  int slots = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string work_dir = "./kickoff-work";
  char host[256] = "worker";
  gethostname(host, sizeof host - 1);
  std::string name = std::string(host) + "-" + std::to_string(getpid());
  int port_first = kickoff::worker::kDefaultFirstPort, port_end = kickoff::worker::kDefaultEndPort;
  app.add_option("--coordinator", url,
                 "Coordinator URL, e.g. http://127.0.0.1:7700 (or KICKOFF_URL)");
  app.add_option("--token-file", token_file, "Bearer token file (or KICKOFF_TOKEN_FILE)");
  app.add_option("--slots", slots, "Tasks at once")->check(CLI::Range(1, 256));
  app.add_option("--work-dir", work_dir, "Where run directories live");
  app.add_option("--name", name, "Worker name in leases");
  app.add_option("--ports", port_first,
                 "First UDP port of the port blocks (blocks of 3 up to --ports-end)");
  app.add_option("--ports-end", port_end, "End of the UDP port range");
  bool no_pin = false;
  app.add_flag(
      "--no-pin-cpus", no_pin,
      "Let every match run on all of the worker's CPUs (default: each slot gets its own share)");
  bool no_sched_batch = false;
  app.add_flag("--no-sched-batch", no_sched_batch,
               "Run synch-mode matches with the normal scheduling policy (default: SCHED_BATCH)");
  bool release_on_term = false;
  app.add_flag(
      "--release-on-term", release_on_term,
      "The first SIGTERM cancels running tasks and gives their leases back (for batch schedulers, "
      "which send SIGKILL soon after); default: it lets them finish, a second one cancels");
  int http_timeout = 30;
  app.add_option("--http-timeout", http_timeout,
                 "Seconds one step of a call to the coordinator may take (connect, send, a chunk, "
                 "the reply)")
      ->check(CLI::Range(1, 3600));
  int retry_for = 1800;
  app.add_option(
         "--retry-for", retry_for,
         "Seconds an upload or a completion is tried again while the coordinator cannot be reached")
      ->check(CLI::Range(0, 7 * 86400));
  int64_t min_free_mb = 1024;
  app.add_option("--min-free-mb", min_free_mb,
                 "Lease nothing while the work directory has less free disk (MB)")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  int64_t part_kb = 512;
  app.add_option("--upload-part-kb", part_kb,
                 "A match's logs go to the coordinator while they grow, in parts of at least this "
                 "many KiB (0: whole, after the match)")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 30));
  int part_ms = 1000;
  app.add_option("--upload-part-ms", part_ms, "How often the growing logs are looked at (ms)")
      ->check(CLI::Range(10, 3'600'000));
  int team_leave_ms = 0;
  app.add_option("--team-leave-ms", team_leave_ms,
                 "How long the teams may take to leave by themselves after the server has exited "
                 "and its logs are closed; then they are stopped (ms)")
      ->check(CLI::Range(0, 600'000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (url.empty() && std::getenv("KICKOFF_URL") != nullptr) {
    url = std::getenv("KICKOFF_URL");
  }
  if (token_file.empty() && std::getenv("KICKOFF_TOKEN_FILE") != nullptr) {
    token_file = std::getenv("KICKOFF_TOKEN_FILE");
  }
  if (url.empty()) {
    std::cerr << "kickoff-worker: --coordinator (or KICKOFF_URL) is required\n";
    return 2;
  }
  auto endpoint = kickoff::client::Endpoint::Parse(url);
  if (!endpoint.ok()) {
    std::cerr << "kickoff-worker: " << endpoint.status().message() << "\n";
    return 2;
  }
  endpoint->timeout = std::chrono::seconds(http_timeout);
  if (!token_file.empty()) {
    auto token = kickoff::ReadTokenFile(token_file);
    if (!token.ok()) {
      std::cerr << "kickoff-worker: " << token.status().message() << "\n";
      return 2;
    }
    endpoint->token = *token;
  }
  kickoff::worker::GroupReaper reaper;
  if (auto s = reaper.Start(); !s.ok()) {
    std::cerr << "kickoff-worker: " << s.message() << "\n";
    return 1;
  }
  // SIGTERM and SIGINT are taken by a thread of their own (sigtimedwait), so
  // that a stop reaches the running tasks at once. Blocked here, before any
  // other thread starts; the processes of a match start with none blocked.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);  // a full quota fails the write (and the task), not the worker

  kickoff::worker::PosixLauncher launcher(kickoff::worker::SelfDirectory());
  kickoff::worker::PortAllocator ports(port_first, port_end,
                                       kickoff::worker::PortAllocator::DefaultLockDir());
  kickoff::worker::WorkerOptions options;
  options.name = name;
  options.slots = slots;
  options.work_dir = work_dir;
  options.pin_cpus = !no_pin;
  options.runner.batch_scheduling = !no_sched_batch;
  options.runner.leave_grace = std::chrono::milliseconds(team_leave_ms);
  options.retry_for = std::chrono::seconds(retry_for);
  options.min_free_bytes = min_free_mb << 20;
  options.part_bytes = part_kb << 10;
  options.part_period = std::chrono::milliseconds(part_ms);
  kickoff::worker::Worker worker(*endpoint, options, launcher, ports, &reaper);
  std::thread watcher([&] {
    const timespec tick{0, 100'000'000};
    while (worker.stop_level() < kickoff::worker::StopLevel::kStopped) {
      const int sig = sigtimedwait(&stop_signals, nullptr, &tick);
      if (sig <= 0) {
        continue;
      }
      const bool cancel =
          release_on_term || worker.stop_level() != kickoff::worker::StopLevel::kRunning;
      spdlog::info("kickoff-worker {}: {}: {}", name, strsignal(sig),
                   cancel ? "cancelling running tasks and giving their leases back"
                          : "no new tasks, running ones finish (a second signal cancels them)");
      worker.Stop();
      if (cancel && worker.stop_level() < kickoff::worker::StopLevel::kGivingBack) {
        worker.Stop();
      }
    }
  });
  spdlog::info("kickoff-worker {}: {} slots, coordinator {}", name, slots, endpoint->ToString());
  int rc = worker.Run();
  watcher.join();
  return rc;
}
