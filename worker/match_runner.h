// MatchRunner: the life of one match on a worker (architecture.md §6), the
// same for minisim and for real rcssserver and team binaries:
//
//  1. a port block (bind-probed, host-locked); a server that says its port is
//     taken is retried on another block without counting as a failure;
//  2. the run directory: conf/ (RCSS_CONF_DIR), logs/, each process's stdout
//     and stderr;
//  3. the server in its own process group, then, once it listens, the left
//     team, then, once the left team has connected, the right team;
//  4. watching: a wall-clock deadline derived from the halves, cycles and
//     mode, a stall detector (the game log stops growing), process exits,
//     cancellation; TERM to every group, a grace period, KILL;
//  5. the result: score and penalties from the game log's team records,
//     cross-checked with the CSV line, validity evidence, the outcome,
//     provenance, timings, exit statuses, and the artifacts to upload.
//
// Run() blocks its calling thread for the match; several runners may run at
// once on different threads (they share the launcher, ports and reaper).
#ifndef KICKOFF_WORKER_MATCH_RUNNER_H_
#define KICKOFF_WORKER_MATCH_RUNNER_H_

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/batch_spec.h"
#include "core/clock.h"
#include "core/enums.h"
#include "core/match_spec.h"
#include "core/server_spec.h"
#include "core/team_spec.h"
#include "worker/group_reaper.h"
#include "worker/port_allocator.h"
#include "worker/process.h"

namespace kickoff::worker {

struct MatchJob {
  MatchSpec match;
  TeamSpec left;
  TeamSpec right;
  ServerSpec server;
  ServerOptions batch_options;  // the batch's overrides of the profile
  LimitsSpec limits;
  std::string run_dir;  // created; the caller removes it
  std::string host = "127.0.0.1";
  // Model files of the teams (empty: none); passed through the registry's model_argv.
  std::string left_model, right_model;
  // The CPUs the server and both teams run on (empty: the worker's).
  std::vector<int> cpus;
};

struct MatchArtifact {
  std::string name;  // "game.rcg.gz", "text.rcl.gz", "server.stdout", ...
  std::string path;
  bool streamed = false;  // a log written while the match ran (StreamedLogs)
};

// The logs a match compresses while the server writes them (LogStream), in
// its run directory: game.rcg.gz and text.rcl.gz. While the match runs they
// only grow; at its end they are its artifacts as they are when
// provenance.streamed_logs says so (else they were written again).
std::vector<MatchArtifact> StreamedLogs(const std::string& run_dir);

struct MatchReport {
  MatchOutcome outcome = MatchOutcome::kServerFailed;
  std::string detail;  // why, for anything but completed
  bool have_score = false;
  int left_score = 0, right_score = 0;
  std::optional<int> left_penalty, right_penalty;
  nlohmann::json validity = nlohmann::json::object();
  nlohmann::json timings = nlohmann::json::object();
  nlohmann::json provenance = nlohmann::json::object();
  nlohmann::json exit_status = nlohmann::json::object();
  std::vector<MatchArtifact> artifacts;
  int port = 0;  // the server port the match ran on
};

struct RunnerOptions {
  std::chrono::milliseconds connect_timeout{30'000};  // for a team's first player
  std::chrono::milliseconds listen_timeout{10'000};   // for the server's ports
  // How long the teams may take to leave by themselves once the server has
  // exited and its logs are closed; then they are stopped (TERM, KILL after
  // kill_grace). The match is over by then: 0 stops them at once. A team
  // that writes something of its own as it exits needs more.
  std::chrono::milliseconds leave_grace{0};
  std::chrono::milliseconds kill_grace{2'000};  // between TERM and KILL
  int port_retries = 5;
  // The match's processes run under SCHED_BATCH when the server is in synch
  // mode, where nothing waits for the wall clock (README, kickoff-worker).
  bool batch_scheduling = true;
};

class MatchRunner {
 public:
  // The clock is what deadlines and waits are measured on (a fake one in
  // tests, with a fake launcher).
  MatchRunner(ProcessLauncher& launcher, PortAllocator& ports, GroupReaper* reaper,
              RunnerOptions options = {}, SteadyClock& clock = SteadyClock::Real())
      : launcher_(launcher), ports_(ports), reaper_(reaper), options_(options), clock_(clock) {}

  MatchReport Run(const MatchJob& job, const std::atomic<bool>& cancel);

  // The options the server gets, in order: profile, batch, both teams, then
  // the worker's own (ports, directories, CSV file, seed; synch mode off when
  // a team cannot do it).
  static ServerOptions EffectiveOptions(const MatchJob& job);
  // The wall-clock deadline of a match with these options.
  static std::chrono::seconds Deadline(const ServerOptions& options, const LimitsSpec& limits);

 private:
  ProcessLauncher& launcher_;
  PortAllocator& ports_;
  GroupReaper* reaper_;
  RunnerOptions options_;
  SteadyClock& clock_;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_MATCH_RUNNER_H_
