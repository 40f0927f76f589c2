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
#include <filesystem>
#include <iostream>
#include <thread>

#include "core/token_file.h"
#include "worker/delivery.h"
#include "worker/worker_host.h"
#include "worker/worker_loop.h"

namespace {

using kickoff::worker::StopLevel;

struct Flags {
  std::string url;
  std::string token_file;
  int http_timeout = 30;
  bool release_on_term = false;
  int port_first = kickoff::worker::kDefaultFirstPort;
  int port_end = kickoff::worker::kDefaultEndPort;
  int slots = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string work_dir = "./kickoff-work";
  std::string artifact_root;
  std::string name;
  bool no_pin = false;
  bool no_sched_batch = false;
  int retry_for = 1800;
  int64_t min_free_mb = 1024;
  int64_t part_kb = 512;
  int part_ms = 1000;
  int team_leave_ms = 0;

  kickoff::worker::WorkerOptions Options() const {
    kickoff::worker::WorkerOptions o;
    o.name = name;
    o.slots = slots;
    o.work_dir = work_dir;
    o.pin_cpus = !no_pin;
    o.runner.batch_scheduling = !no_sched_batch;
    o.runner.leave_grace = std::chrono::milliseconds(team_leave_ms);
    o.retry_for = std::chrono::seconds(retry_for);
    o.min_free_bytes = min_free_mb << 20;
    o.part_bytes = part_kb << 10;
    o.part_period = std::chrono::milliseconds(part_ms);
    if (!artifact_root.empty()) {
      std::error_code ec;
      o.artifact_root = std::filesystem::absolute(artifact_root, ec).lexically_normal().string();
    }
    return o;
  }
};

void AddFlags(CLI::App& app, Flags& f) {
  app.add_option("--coordinator", f.url,
                 "Coordinator URL, e.g. http://127.0.0.1:7700 (or KICKOFF_URL)");
  app.add_option("--token-file", f.token_file, "Bearer token file (or KICKOFF_TOKEN_FILE)");
  app.add_option("--slots", f.slots, "Tasks at once")->check(CLI::Range(1, 256));
  app.add_option("--work-dir", f.work_dir, "Where run directories live");
  app.add_option("--name", f.name, "Worker name in leases");
  app.add_option("--ports", f.port_first,
                 "First UDP port of the port blocks (blocks of 3 up to --ports-end)");
  app.add_option("--ports-end", f.port_end, "End of the UDP port range");
  app.add_flag(
      "--no-pin-cpus", f.no_pin,
      "Let every match run on all of the worker's CPUs (default: each slot gets its own share)");
  app.add_flag("--no-sched-batch", f.no_sched_batch,
               "Run synch-mode matches with the normal scheduling policy (default: SCHED_BATCH)");
  app.add_flag(
      "--release-on-term", f.release_on_term,
      "The first SIGTERM cancels running tasks and gives their leases back (for batch schedulers, "
      "which send SIGKILL soon after); default: it lets them finish, a second one cancels");
  app.add_option("--http-timeout", f.http_timeout,
                 "Seconds one step of a call to the coordinator may take (connect, send, a chunk, "
                 "the reply)")
      ->check(CLI::Range(1, 3600));
  app.add_option(
         "--retry-for", f.retry_for,
         "Seconds an upload or a completion is tried again while the coordinator cannot be reached")
      ->check(CLI::Range(0, 7 * 86400));
  app.add_option("--min-free-mb", f.min_free_mb,
                 "Lease nothing while the work directory has less free disk (MB)")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  app.add_option("--upload-part-kb", f.part_kb,
                 "A match's logs go to the coordinator while they grow, in parts of at least this "
                 "many KiB (0: whole, after the match)")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 30));
  app.add_option("--artifact-root", f.artifact_root,
                 "Directory shared with kickoffd (its --artifact-root): logs and shards are "
                 "written there instead of uploaded, and read there in place");
  app.add_option("--upload-part-ms", f.part_ms, "How often the growing logs are looked at (ms)")
      ->check(CLI::Range(10, 3'600'000));
  app.add_option("--team-leave-ms", f.team_leave_ms,
                 "How long the teams may take to leave by themselves after the server has exited "
                 "and its logs are closed; then they are stopped (ms)")
      ->check(CLI::Range(0, 600'000));
}

// The coordinator's address and token: flags, then KICKOFF_URL and
// KICKOFF_TOKEN_FILE.
kickoff::Result<kickoff::client::Endpoint> EndpointOf(Flags& f) {
  if (f.url.empty() && std::getenv("KICKOFF_URL") != nullptr) {
    f.url = std::getenv("KICKOFF_URL");
  }
  if (f.token_file.empty() && std::getenv("KICKOFF_TOKEN_FILE") != nullptr) {
    f.token_file = std::getenv("KICKOFF_TOKEN_FILE");
  }
  if (f.url.empty()) {
    return kickoff::Status::InvalidArgument("--coordinator (or KICKOFF_URL) is required");
  }
  KICKOFF_ASSIGN_OR_RETURN(kickoff::client::Endpoint endpoint,
                           kickoff::client::Endpoint::Parse(f.url));
  endpoint.timeout = std::chrono::seconds(f.http_timeout);
  if (!f.token_file.empty()) {
    KICKOFF_ASSIGN_OR_RETURN(endpoint.token, kickoff::ReadTokenFile(f.token_file));
  }
  return endpoint;
}

// SIGTERM and SIGINT as stops of the worker, taken by a thread of their own
// (sigtimedwait) until the worker has stopped: the first drains (or, with
// --release-on-term, gives the leases back), a second gives them back.
void WatchSignals(kickoff::worker::Worker& worker, const sigset_t& stop_signals,
                  bool release_on_term, const std::string& name) {
  const timespec tick{0, 100'000'000};
  while (worker.stop_level() < StopLevel::kStopped) {
    const int sig = sigtimedwait(&stop_signals, nullptr, &tick);
    if (sig <= 0) {
      continue;
    }
    const bool cancel = release_on_term || worker.stop_level() != StopLevel::kRunning;
    spdlog::info("kickoff-worker {}: {}: {}", name, strsignal(sig),
                 cancel ? "cancelling running tasks and giving their leases back"
                        : "no new tasks, running ones finish (a second signal cancels them)");
    worker.Stop();
    if (cancel && worker.stop_level() < StopLevel::kGivingBack) {
      worker.Stop();
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"kickoff-worker: runs matches for a kickoff coordinator"};
  Flags flags;
  char host[256] = "worker";
  gethostname(host, sizeof host - 1);
  flags.name = std::string(host) + "-" + std::to_string(getpid());
  AddFlags(app, flags);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  auto endpoint = EndpointOf(flags);
  if (!endpoint.ok()) {
    std::cerr << "kickoff-worker: " << endpoint.status().message() << "\n";
    return 2;
  }
  if (!flags.artifact_root.empty()) {
    // Both must see the same directory before anything is written into it.
    kickoff::client::HttpCoordinator api(*endpoint);
    const kickoff::Status same = kickoff::worker::CheckArtifactRoot(
        api, flags.Options().artifact_root, std::chrono::seconds(60));
    if (!same.ok()) {
      std::cerr << "kickoff-worker: --artifact-root " << flags.artifact_root << ": "
                << same.message() << "\n";
      return 2;
    }
  }
  auto worker_host = kickoff::worker::WorkerHost::Start(flags.port_first, flags.port_end);
  if (!worker_host.ok()) {
    std::cerr << "kickoff-worker: " << worker_host.status().message() << "\n";
    return 1;
  }
  // SIGTERM and SIGINT are taken by a thread of their own, so that a stop
  // reaches the running tasks at once. Blocked here, before any other thread
  // starts; the processes of a match start with none blocked.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);  // a full quota fails the write (and the task), not the worker
  std::unique_ptr<kickoff::worker::Worker> worker =
      (*worker_host)->MakeWorker(*endpoint, flags.Options());
  std::thread watcher(
      [&] { WatchSignals(*worker, stop_signals, flags.release_on_term, flags.name); });
  spdlog::info("kickoff-worker {}: {} slots, coordinator {}", flags.name, flags.slots,
               endpoint->ToString());
  const int rc = worker->Run();
  watcher.join();
  return rc;
}
