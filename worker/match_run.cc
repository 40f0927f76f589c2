#include "worker/match_run.h"

#include <filesystem>
#include <thread>

#include "core/utf8.h"
#include "worker/run_files.h"

namespace kickoff::worker {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

MatchRun::MatchRun(const MatchJob& job, const RunnerOptions& options, ProcessLauncher& launcher,
                   PortAllocator& ports, GroupReaper* reaper, SteadyClock& clock,
                   const std::atomic<bool>& cancel)
    : job_(job),
      options_(options),
      launcher_(launcher),
      ports_(ports),
      reaper_(reaper),
      clock_(clock),
      cancel_(cancel) {
  // The server and the teams run in other directories: only absolute paths.
  job_.run_dir = fs::absolute(job_.run_dir).lexically_normal().string();
}

MatchReport MatchRun::Run() {
  if (!Prepare() || !StartServer() || !StartTeams()) {
    return std::move(rep_);
  }
  const StopReason stop = Watch();
  EndProcesses(stop);
  const Outcome outcome = ClassifyOutcome(CollectEvidence(stop));
  rep_.outcome = outcome.outcome;
  rep_.detail = outcome.detail;
  PackArtifacts();
  return std::move(rep_);
}

std::vector<Process*> MatchRun::Started() const {
  std::vector<Process*> v;
  for (auto [who, p] : Named()) {
    v.push_back(p);
  }
  return v;
}

void MatchRun::StopProcesses() {
  TerminateGroups(Started(), options_.kill_grace, clock_);
  if (reaper_ != nullptr) {
    for (Process* p : Started()) {
      reaper_->Remove(p->pid());
    }
  }
}

bool MatchRun::Fail(MatchOutcome outcome, std::string detail, bool with_exits) {
  rep_.outcome = outcome;
  rep_.detail = std::move(detail);
  StopProcesses();
  if (with_exits) {
    for (auto [who, p] : Named()) {
      if (auto e = p->Poll()) {
        rep_.exit_status[who] = e->ToString();
      }
    }
  }
  return false;
}

Status MatchRun::Launch(const char* who, const std::vector<std::string>& argv,
                        const std::string& cwd, const Environment& env,
                        std::unique_ptr<Process>* out) {
  ProcessSpec spec;
  spec.argv = argv;
  spec.cwd = cwd;
  spec.env = env;
  spec.env["RCSS_CONF_DIR"] = conf_;
  spec.stdout_path = job_.run_dir + "/" + who + ".stdout";
  spec.stderr_path = job_.run_dir + "/" + who + ".stderr";
  spec.cpus = job_.cpus;
  spec.batch_scheduling = batch_scheduling_;
  argv_json_[who] = argv;
  program_of_[who] = argv.empty() ? "" : argv[0];
  KICKOFF_ASSIGN_OR_RETURN(*out, launcher_.Launch(spec));
  if (reaper_ != nullptr) {
    reaper_->Add((*out)->pid());
  }
  scheduling_[who] = (*out)->Scheduling();
  return Status::Ok();
}

// The run directory, the server's options, and the profile's and teams'
// placeholders that do not depend on the ports.
bool MatchRun::Prepare() {
  conf_ = job_.run_dir + "/conf";
  logs_ = job_.run_dir + "/logs";
  art_ = job_.run_dir + "/artifacts";
  std::error_code ec;
  fs::create_directories(conf_, ec);
  fs::create_directories(logs_, ec);
  fs::permissions(job_.run_dir, fs::perms::owner_all, fs::perm_options::replace, ec);
  server_options_ = MatchRunner::EffectiveOptions(job_);
  deadline_ = MatchRunner::Deadline(server_options_, job_.limits);
  stall_after_ = std::chrono::seconds(job_.limits.stall_seconds);
  const auto synch = server_options_.find("server::synch_mode");
  batch_scheduling_ =
      options_.batch_scheduling && synch != server_options_.end() && OptionIsTrue(synch->second);

  ArgvValues fixed;
  fixed.run_dir = job_.run_dir;
  Result<std::string> binary = ExpandPlaceholders(job_.server.binary, fixed);
  Result<Environment> env = ExpandEnvironment(job_.server.env, fixed);
  for (const Status& s : {binary.status(), env.status()}) {
    if (!s.ok()) {
      return Fail(MatchOutcome::kSpawnFailed,
                  "server profile " + job_.server.name + ": " + s.message() + " on this worker");
    }
  }
  server_binary_ = *binary;
  server_env_ = *env;
  for (int i = 0; i < 2; ++i) {
    const TeamSpec& t = i == 0 ? job_.left : job_.right;
    const std::string side = i == 0 ? "left" : "right";
    Result<std::string> cwd = ExpandPlaceholders(t.working_dir, fixed);
    if (!cwd.ok()) {
      return Fail(MatchOutcome::kSpawnFailed, side + " team " + t.name + ": working_dir: " +
                                                  cwd.status().message() + " on this worker");
    }
    cwds_[i] = cwd->empty() ? job_.run_dir : *cwd;
    if (std::error_code dir_ec; !fs::is_directory(cwds_[i], dir_ec)) {
      return Fail(MatchOutcome::kTeamFailed, side + " team " + t.name + ": its working directory " +
                                                 cwds_[i] + " does not exist on this worker");
    }
  }
  return true;
}

// 1-3: ports and the server, on another block when the server finds its
// port taken after all (that is not a failure).
bool MatchRun::StartServer() {
  std::set<int> avoid;
  for (int attempt = 0; attempt <= options_.port_retries; ++attempt) {
    switch (StartServerOnNewBlock(avoid)) {
      case ServerStart::kListening:
        rep_.port = block_->server();
        rep_.timings["spawn_ms"] = MsSince(clock_.Now());
        return true;
      case ServerStart::kFailed:
        return false;
      case ServerStart::kPortTaken:
        break;
    }
  }
  return Fail(MatchOutcome::kServerFailed, "every port block tried was taken");
}

MatchRun::ServerStart MatchRun::StartServerOnNewBlock(std::set<int>& avoid) {
  Result<std::unique_ptr<PortBlock>> b = ports_.Acquire(avoid);
  if (!b.ok()) {
    Fail(MatchOutcome::kServerFailed, b.status().message());
    return ServerStart::kFailed;
  }
  block_ = std::move(b).value();
  const std::vector<int> ports = {block_->server(), block_->coach(), block_->olcoach()};
  std::vector<std::string> argv = {server_binary_};
  ServerOptions with_ports = server_options_;
  with_ports["server::port"] = ports[0];
  with_ports["server::coach_port"] = ports[1];
  with_ports["server::olcoach_port"] = ports[2];
  for (const auto& [k, v] : with_ports) {
    argv.push_back(FormatServerArg(k, v));
  }
  const std::string stderr_path = job_.run_dir + "/server.stderr";
  std::error_code ec;
  fs::remove(stderr_path, ec);
  block_->ReleaseProbes();
  rep_.timings["server_started_at_ms"] = NowMs();
  if (Status s = Launch("server", argv, job_.run_dir, server_env_, &server_); !s.ok()) {
    Fail(MatchOutcome::kSpawnFailed, "server: " + s.message());
    return ServerStart::kFailed;
  }
  const auto until = clock_.Now() + options_.listen_timeout;
  while (clock_.Now() < until) {
    if (std::optional<ProcessExit> e = server_->Poll()) {
      const std::string err = ReadTail(stderr_path);
      if (err.find("Error initializing sockets") != std::string::npos ||
          err.find("Address already in use") != std::string::npos) {
        avoid.insert(block_->server());
        rep_.provenance["port_retries"] = static_cast<int>(avoid.size());
        if (reaper_ != nullptr) {
          reaper_->Remove(server_->pid());
        }
        server_.reset();
        return ServerStart::kPortTaken;
      }
      rep_.exit_status["server"] = e->ToString();
      Fail(MatchOutcome::kServerFailed, "the server exited before it listened (" + e->ToString() +
                                            "): " + FirstLine(err.substr(0, 300)));
      return ServerStart::kFailed;
    }
    if (server_->HoldsUdpPorts(ports)) {
      return ServerStart::kListening;
    }
    clock_.SleepFor(5ms);
  }
  Fail(MatchOutcome::kServerFailed, "the server did not bind its ports within " +
                                        std::to_string(options_.listen_timeout.count()) + " ms");
  return ServerStart::kFailed;
}

Result<TeamCommand> MatchRun::TeamCommandOf(const TeamSpec& t, char side) const {
  ArgvValues v;
  v.host = job_.host;
  v.port = block_->server();
  v.coach_port = block_->coach();
  v.olcoach_port = block_->olcoach();
  v.team_name = t.team_name;
  v.seed = job_.match.seed;
  v.run_dir = job_.run_dir;
  v.side = std::string(1, side);
  const std::string& model = side == 'l' ? job_.left_model : job_.right_model;
  TeamCommand c;
  KICKOFF_ASSIGN_OR_RETURN(c.argv, ExpandArgv(t.argv, v));
  KICKOFF_ASSIGN_OR_RETURN(c.env, ExpandEnvironment(t.env, v));
  if (!model.empty()) {
    v.model = model;
    KICKOFF_ASSIGN_OR_RETURN(std::vector<std::string> extra, ExpandArgv(t.model_argv, v));
    c.argv.insert(c.argv.end(), extra.begin(), extra.end());
  }
  return c;
}

Status MatchRun::LaunchTeam(const char* who, const TeamSpec& t, const std::string& cwd,
                            std::unique_ptr<Process>* out) {
  Result<TeamCommand> c = TeamCommandOf(t, who[0]);
  if (!c.ok()) {
    return Status::NotFound(c.status().message() + " on this worker");
  }
  return Launch(who, c->argv, cwd, c->env, out);
}

bool MatchRun::Connected(const TeamSpec& t) const {
  if (ReadTail(logs_ + "/incomplete.rcl").find("Recv " + t.team_name + "_") != std::string::npos) {
    return true;
  }
  return ReadTail(job_.run_dir + "/server.stdout").find("player (" + t.team_name + " ") !=
         std::string::npos;
}

// Teams: the left one, then, once it is in, the right one.
bool MatchRun::StartTeams() {
  if (Status s = LaunchTeam("left", job_.left, cwds_[0], &left_); !s.ok()) {
    return Fail(MatchOutcome::kSpawnFailed, "left team " + job_.left.name + ": " + s.message());
  }
  if (!WaitUntilLeftIsIn()) {
    return false;
  }
  if (Status s = LaunchTeam("right", job_.right, cwds_[1], &right_); !s.ok()) {
    return Fail(MatchOutcome::kSpawnFailed, "right team " + job_.right.name + ": " + s.message());
  }
  return true;
}

bool MatchRun::WaitUntilLeftIsIn() {
  const std::string team = "left team " + job_.left.name;
  const auto until = clock_.Now() + options_.connect_timeout;
  while (clock_.Now() < until && !cancel_) {
    if (Connected(job_.left)) {
      return true;
    }
    std::optional<ProcessExit> e = left_->Poll();
    if (e && !(e->exited && e->code == 0 && job_.left.detaches)) {
      return Fail(MatchOutcome::kTeamFailed,
                  team + " exited before connecting (" + e->ToString() + ")", true);
    }
    if (e && !left_->GroupAlive()) {
      return Fail(MatchOutcome::kTeamFailed, team + " left nothing running before connecting",
                  true);
    }
    if (server_->Poll()) {
      break;
    }
    clock_.SleepFor(10ms);
  }
  if (cancel_) {
    return true;  // the watch sees it at once
  }
  return Fail(MatchOutcome::kTeamFailed,
              team + " did not connect within " +
                  std::to_string(options_.connect_timeout.count() / 1000) + " s",
              true);
}

void MatchRun::NoteExecutables() {
  for (auto [who, p] : Named()) {
    for (const std::string& exe : p->Executables()) {
      if (ran_[who].insert(exe).second) {
        (void)ProgramHash(exe);  // hashed now, while the match runs, not after it
      }
    }
  }
}

// 4: watch until something ends the match.
StopReason MatchRun::Watch() {
  std::error_code ec;
  fs::create_directories(art_, ec);
  const std::string running_rcg = logs_ + "/incomplete.rcg";
  const std::vector<MatchArtifact> stream_to = StreamedLogs(job_.run_dir);
  rcg_stream_ = std::make_unique<LogStream>(running_rcg, stream_to[0].path, &streamed_summary_);
  rcl_stream_ = std::make_unique<LogStream>(logs_ + "/incomplete.rcl", stream_to[1].path, nullptr);
  NoteExecutables();  // the server listens and both teams have started
  auto next_look = clock_.Now() + 1s;
  int64_t last_size = -1;
  auto last_growth = clock_.Now();
  std::optional<StopReason> stop;
  while (!stop) {
    rcg_stream_->Pump();
    rcl_stream_->Pump();
    if (clock_.Now() >= next_look) {
      NoteExecutables();
      next_look = clock_.Now() + 1s;
    }
    if (cancel_) {
      stop = StopReason::kCancelled;
      break;
    }
    if (server_->Poll()) {
      stop = StopReason::kServerExit;
      break;
    }
    for (auto [p, died, detaches] : {std::tuple{&left_, &left_died_, job_.left.detaches},
                                     std::tuple{&right_, &right_died_, job_.right.detaches}}) {
      if (!*died) {
        if (auto e = (*p)->Poll(); e && !(e->exited && (e->code == 0 || detaches))) {
          *died = e;  // a team died while the match ran
        }
      }
    }
    const auto now = clock_.Now();
    if (now - t0_ > deadline_) {
      stop = StopReason::kTimeout;
      break;
    }
    const int64_t size = FileSize(running_rcg);
    if (size != last_size) {
      last_size = size;
      last_growth = now;
      if (!kick_off_ms_ && size > 0 &&
          ReadTail(running_rcg, 65536).find("\n(show ") != std::string::npos) {
        kick_off_ms_ = NowMs();
      }
    } else if (kick_off_ms_ && now - last_growth > stall_after_) {
      stop = StopReason::kStalled;
      break;
    }
    clock_.SleepFor(50ms);
  }
  end_at_ = clock_.Now();
  return *stop;
}

// The logs: read to their ends, their streamed copies closed, the game log
// summarised.
void MatchRun::FinishLogs() {
  rcg_ = FindLog(logs_, ".rcg");
  rcl_ = FindLog(logs_, ".rcl");
  rcg_streamed_ = !rcg_.empty() && rcg_stream_->Finish(rcg_).ok();
  rcl_streamed_ = !rcl_.empty() && rcl_stream_->Finish(rcl_).ok();
  after_exit_["logs_closed_ms"] = MsSinceEnd();
}

// Once the server has exited its logs are whole: they are finished while the
// teams leave. After any other stop, once every process is gone.
void MatchRun::EndProcesses(StopReason stop) {
  if (stop == StopReason::kServerExit) {
    FinishLogs();
    // Teams leave by themselves when they see the server gone, within a
    // cycle or so; what is left of them after leave_grace is stopped.
    const auto until = clock_.Now() + options_.leave_grace;
    while (clock_.Now() < until && (left_->GroupAlive() || right_->GroupAlive())) {
      left_->Poll();
      right_->Poll();
      clock_.SleepFor(5ms);
    }
    after_exit_["teams_stopped"] = json::array();
    for (auto [who, p] : {std::pair{"left", &left_}, std::pair{"right", &right_}}) {
      if ((*p)->GroupAlive()) {
        after_exit_["teams_stopped"].push_back(who);
      }
    }
  }
  after_exit_["teams_left_ms"] = MsSinceEnd();
  StopProcesses();
  block_.reset();
  after_exit_["processes_gone_ms"] = MsSinceEnd();
  if (stop != StopReason::kServerExit) {
    FinishLogs();
  }
}

}  // namespace kickoff::worker
