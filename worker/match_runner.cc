#include "worker/match_runner.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <map>
#include <mutex>
#include <thread>

#include "analysis/match_summary.h"
#include "core/clock.h"
#include "core/sha256.h"
#include "core/utf8.h"
#include "worker/log_stream.h"

namespace kickoff::worker {
namespace {

// sha256 of a program, remembered per path, size and modification time: the
// same binaries start every match.
Result<std::string> ProgramHash(const std::string& path) {
  static std::mutex mu;
  static std::map<std::string, std::pair<std::string, std::string>> cache;  // path -> (stamp, sha256)
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return Status::NotFound(path + ": cannot stat");
  }
  const std::string stamp = std::to_string(st.st_size) + "/" + std::to_string(st.st_mtim.tv_sec) + "." +
                            std::to_string(st.st_mtim.tv_nsec) + "/" + std::to_string(st.st_ino);
  {
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = cache.find(path); it != cache.end() && it->second.first == stamp) {
      return it->second.second;
    }
  }
  KICKOFF_ASSIGN_OR_RETURN(FileDigest d, Sha256File(path));
  std::lock_guard<std::mutex> lock(mu);
  cache[path] = {stamp, d.sha256};
  return d.sha256;
}

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

int64_t OptInt(const ServerOptions& o, const std::string& name, int64_t def) {
  auto it = o.find(name);
  if (it == o.end()) {
    return def;
  }
  if (auto n = AsNumber(it->second)) {
    return static_cast<int64_t>(*n);
  }
  if (auto text = AsString(it->second)) {
    try {
      return std::stoll(*text);
    } catch (...) {
      return def;
    }
  }
  return def;
}

bool OptBool(const ServerOptions& o, const std::string& name, bool def) {
  auto it = o.find(name);
  return it == o.end() ? def : OptionIsTrue(it->second);
}

std::string ReadText(const std::string& path, size_t max_bytes = 1 << 20) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return {};
  }
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  std::streamoff start = size > static_cast<std::streamoff>(max_bytes) ? size - static_cast<std::streamoff>(max_bytes) : 0;
  in.seekg(start);
  std::string s(static_cast<size_t>(size - start), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return s;
}

int64_t FileSize(const std::string& path) {
  std::error_code ec;
  auto n = fs::file_size(path, ec);
  return ec ? -1 : static_cast<int64_t>(n);
}

// The game (or text) log of a finished or killed server: the renamed file
// when there is one, else incomplete.*.
std::string FindLog(const std::string& dir, const std::string& ext) {
  std::string renamed, incomplete;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string name = e.path().filename().string();
    bool match = name.size() > ext.size() &&
                 (name.compare(name.size() - ext.size(), ext.size(), ext) == 0 ||
                  (name.size() > ext.size() + 3 &&
                   name.compare(name.size() - ext.size() - 3, ext.size() + 3, ext + ".gz") == 0));
    if (!match) {
      continue;
    }
    (name.rfind("incomplete", 0) == 0 ? incomplete : renamed) = e.path().string();
  }
  return renamed.empty() ? incomplete : renamed;
}

Status GzipTo(const std::string& src, const std::string& dst) {
  if (src.size() > 3 && src.compare(src.size() - 3, 3, ".gz") == 0) {
    std::error_code ec;
    fs::copy_file(src, dst, fs::copy_options::overwrite_existing, ec);
    return ec ? Status::IoError(dst + ": " + ec.message()) : Status::Ok();
  }
  std::FILE* in = std::fopen(src.c_str(), "rb");
  if (in == nullptr) {
    return Status::NotFound(src + ": cannot open");
  }
  gzFile out = gzopen(dst.c_str(), "wb1");  // fast: this is on the path to the result
  if (out == nullptr) {
    std::fclose(in);
    return Status::IoError(dst + ": cannot create");
  }
  char buf[1 << 16];
  size_t n;
  bool ok = true;
  while ((n = std::fread(buf, 1, sizeof buf, in)) > 0) {
    if (gzwrite(out, buf, static_cast<unsigned>(n)) != static_cast<int>(n)) {
      ok = false;
      break;
    }
  }
  std::fclose(in);
  if (gzclose(out) != Z_OK || !ok) {
    return Status::IoError(dst + ": write failed (disk full?)");
  }
  return Status::Ok();
}

// The last CSVSaver row: left score, right score (nullopt without one).
std::optional<std::pair<int, int>> CsvScore(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty() && line.rfind("time,", 0) != 0) {
      last = line;
    }
  }
  if (last.empty()) {
    return std::nullopt;
  }
  std::vector<std::string> fields;
  std::stringstream ss(last);
  std::string f;
  while (std::getline(ss, f, ',')) {
    fields.push_back(f);
  }
  if (fields.size() < 7) {
    return std::nullopt;
  }
  try {
    return std::make_pair(std::stoi(fields[5]), std::stoi(fields[6]));
  } catch (...) {
    return std::nullopt;
  }
}

std::vector<std::string> SeedLines(const std::string& out) {
  std::vector<std::string> seeds;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("Seed:") != std::string::npos) {
      seeds.push_back(line);
    }
  }
  return seeds;
}

std::string FirstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

}  // namespace

ServerOptions MatchRunner::EffectiveOptions(const MatchJob& job) {
  ServerOptions o = job.server.options;
  for (const auto* src : {&job.batch_options, &job.left.server_options, &job.right.server_options}) {
    for (const auto& [k, v] : *src) {
      o[k] = v;
    }
  }
  const std::string logs = job.run_dir + "/logs";
  o["server::game_log_dir"] = logs;
  o["server::text_log_dir"] = logs;
  o["CSVSaver::filename"] = job.run_dir + "/results.csv";
  o["player::random_seed"] = static_cast<int64_t>(job.match.seed);
  if (!job.left.synch_mode || !job.right.synch_mode) {
    o["server::synch_mode"] = false;
  }
  return o;
}

std::chrono::seconds MatchRunner::Deadline(const ServerOptions& o, const LimitsSpec& limits) {
  if (limits.match_seconds > 0) {
    return std::chrono::seconds(limits.match_seconds);
  }
  const bool synch = OptBool(o, "server::synch_mode", false);
  const double step = OptInt(o, "server::simulator_step", 100) / 1000.0 *
                      static_cast<double>(std::max<int64_t>(1, OptInt(o, "server::slow_down_factor", 1)));
  const int64_t half = OptInt(o, "server::half_time", 300);
  const int64_t halves = OptInt(o, "server::nr_normal_halfs", 2);
  const int64_t extra = OptInt(o, "server::nr_extra_halfs", 2);
  const int64_t extra_half = OptInt(o, "server::extra_half_time", 100);
  double cycles = static_cast<double>(std::max<int64_t>(half, 0) * halves + extra_half * extra) * 10.0;
  if (OptBool(o, "server::penalty_shoot_outs", true)) {
    cycles += 3000;  // a long shoot-out
  }
  // Waits are counted in steps; before kick-off a synch step lasts 50 ms.
  const double pre_step = synch ? 0.05 : step;
  const double waits = static_cast<double>(OptInt(o, "server::connect_wait", 300)) * pre_step +
                       static_cast<double>(OptInt(o, "server::kick_off_wait", 100) * (halves + extra)) * pre_step +
                       static_cast<double>(OptInt(o, "server::game_over_wait", 100)) * step;
  // Synch mode is as fast as the teams; allow the normal-mode pace anyway.
  return std::chrono::seconds(static_cast<int64_t>(cycles * step + waits) + 60);
}

std::vector<MatchArtifact> StreamedLogs(const std::string& run_dir) {
  return {{"game.rcg.gz", run_dir + "/artifacts/game.rcg.gz"},
          {"text.rcl.gz", run_dir + "/artifacts/text.rcl.gz"}};
}

MatchReport MatchRunner::Run(const MatchJob& relative_job, const std::atomic<bool>& cancel) {
  // The server and the teams run in other directories: only absolute paths.
  MatchJob absolute_job = relative_job;
  absolute_job.run_dir = fs::absolute(absolute_job.run_dir).lexically_normal().string();
  const MatchJob& job = absolute_job;
  MatchReport rep;
  const int64_t started_ms = NowMs();
  const auto t0 = Clock::now();
  auto ms_since = [&](Clock::time_point t) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(t - t0).count();
  };
  const std::string conf = job.run_dir + "/conf";
  const std::string logs = job.run_dir + "/logs";
  std::error_code ec;
  fs::create_directories(conf, ec);
  fs::create_directories(logs, ec);
  fs::permissions(job.run_dir, fs::perms::owner_all, fs::perm_options::replace, ec);

  ServerOptions options = EffectiveOptions(job);
  const auto deadline = Deadline(options, job.limits);
  const auto stall_after = std::chrono::seconds(job.limits.stall_seconds);
  json argv_json = json::object();
  std::map<std::string, std::string> program_of;  // who -> argv[0]
  json scheduling = json::object();  // the policy each process got
  const bool batch_scheduling =
      options_.batch_scheduling && OptBool(options, "server::synch_mode", false);

  std::unique_ptr<Process> server, left, right;
  std::unique_ptr<PortBlock> block;
  auto all = [&] {
    std::vector<Process*> v;
    for (auto* p : {&server, &left, &right}) {
      if (*p) {
        v.push_back(p->get());
      }
    }
    return v;
  };
  auto finish_processes = [&] {
    TerminateGroups(all(), options_.kill_grace);
    if (reaper_ != nullptr) {
      for (Process* p : all()) {
        reaper_->Remove(p->pid());
      }
    }
  };
  auto launch = [&](const char* who, const std::vector<std::string>& argv, const std::string& cwd,
                    const Environment& env, std::unique_ptr<Process>* out) -> Status {
    ProcessSpec spec;
    spec.argv = argv;
    spec.cwd = cwd;
    spec.env = env;
    spec.env["RCSS_CONF_DIR"] = conf;
    spec.stdout_path = job.run_dir + "/" + who + ".stdout";
    spec.stderr_path = job.run_dir + "/" + who + ".stderr";
    spec.cpus = job.cpus;
    spec.batch_scheduling = batch_scheduling;
    argv_json[who] = argv;
    program_of[who] = argv.empty() ? "" : argv[0];
    auto r = launcher_.Launch(spec);
    if (!r.ok()) {
      return r.status();
    }
    *out = std::move(r).value();
    if (reaper_ != nullptr) {
      reaper_->Add((*out)->pid());
    }
    scheduling[who] = SchedulingPolicy((*out)->pid());
    return Status::Ok();
  };

  // The profile's and the teams' placeholders that do not depend on the ports.
  ArgvValues fixed;
  fixed.run_dir = job.run_dir;
  Result<std::string> server_binary = ExpandPlaceholders(job.server.binary, fixed);
  Result<Environment> server_env = ExpandEnvironment(job.server.env, fixed);
  for (const Status& s : {server_binary.status(), server_env.status()}) {
    if (!s.ok()) {
      rep.outcome = MatchOutcome::kSpawnFailed;
      rep.detail = "server profile " + job.server.name + ": " + s.message() + " on this worker";
      return rep;
    }
  }
  std::string cwds[2];
  for (int i = 0; i < 2; ++i) {
    const TeamSpec& t = i == 0 ? job.left : job.right;
    Result<std::string> cwd = ExpandPlaceholders(t.working_dir, fixed);
    if (!cwd.ok()) {
      rep.outcome = MatchOutcome::kSpawnFailed;
      rep.detail = std::string(i == 0 ? "left" : "right") + " team " + t.name + ": working_dir: " +
                   cwd.status().message() + " on this worker";
      return rep;
    }
    cwds[i] = cwd->empty() ? job.run_dir : *cwd;
    if (std::error_code dir_ec; !fs::is_directory(cwds[i], dir_ec)) {
      rep.outcome = MatchOutcome::kTeamFailed;
      rep.detail = std::string(i == 0 ? "left" : "right") + " team " + t.name +
                   ": its working directory " + cwds[i] + " does not exist on this worker";
      return rep;
    }
  }
  const std::string& left_cwd = cwds[0];
  const std::string& right_cwd = cwds[1];

  // 1-3: ports and the server, retried when the server finds its port taken.
  std::set<int> avoid;
  bool listening = false;
  for (int attempt = 0; attempt <= options_.port_retries && !listening; ++attempt) {
    auto b = ports_.Acquire(avoid);
    if (!b.ok()) {
      rep.outcome = MatchOutcome::kServerFailed;
      rep.detail = b.status().message();
      return rep;
    }
    block = std::move(b).value();
    std::vector<std::string> argv = {*server_binary};
    ServerOptions with_ports = options;
    with_ports["server::port"] = block->server();
    with_ports["server::coach_port"] = block->coach();
    with_ports["server::olcoach_port"] = block->olcoach();
    for (const auto& [k, v] : with_ports) {
      argv.push_back(FormatServerArg(k, v));
    }
    fs::remove(job.run_dir + "/server.stderr", ec);
    block->ReleaseProbes();
    rep.timings["server_started_at_ms"] = NowMs();
    Status s = launch("server", argv, job.run_dir, *server_env, &server);
    if (!s.ok()) {
      rep.outcome = MatchOutcome::kSpawnFailed;
      rep.detail = "server: " + s.message();
      return rep;
    }
    auto until = Clock::now() + options_.listen_timeout;
    while (Clock::now() < until) {
      if (auto e = server->Poll()) {
        std::string err = ReadText(job.run_dir + "/server.stderr");
        if (err.find("Error initializing sockets") != std::string::npos ||
            err.find("Address already in use") != std::string::npos) {
          avoid.insert(block->server());  // taken after all: another block, not a failure
          rep.provenance["port_retries"] = static_cast<int>(avoid.size());
          if (reaper_ != nullptr) {
            reaper_->Remove(server->pid());
          }
          server.reset();
          break;
        }
        rep.outcome = MatchOutcome::kServerFailed;
        rep.detail = "the server exited before it listened (" + e->ToString() + "): " +
                     FirstLine(err.substr(0, 300));
        rep.exit_status["server"] = e->ToString();
        finish_processes();
        return rep;
      }
      if (GroupHoldsUdpPorts(server->pid(), {block->server(), block->coach(), block->olcoach()})) {
        listening = true;
        break;
      }
      std::this_thread::sleep_for(5ms);
    }
    if (!listening && server) {
      rep.outcome = MatchOutcome::kServerFailed;
      rep.detail = "the server did not bind its ports within " +
                   std::to_string(options_.listen_timeout.count()) + " ms";
      finish_processes();
      return rep;
    }
  }
  if (!listening) {
    rep.outcome = MatchOutcome::kServerFailed;
    rep.detail = "every port block tried was taken";
    return rep;
  }
  rep.port = block->server();
  const auto listen_at = Clock::now();
  rep.timings["spawn_ms"] = ms_since(listen_at);

  // Teams: left, wait until it is in, right.
  // The command line and environment of a team's start command.
  struct TeamCommand {
    std::vector<std::string> argv;
    Environment env;
  };
  auto team_command = [&](const TeamSpec& t, char side) -> Result<TeamCommand> {
    ArgvValues v;
    v.host = job.host;
    v.port = block->server();
    v.coach_port = block->coach();
    v.olcoach_port = block->olcoach();
    v.team_name = t.team_name;
    v.seed = job.match.seed;
    v.run_dir = job.run_dir;
    v.side = std::string(1, side);
    const std::string& model = side == 'l' ? job.left_model : job.right_model;
    TeamCommand c;
    KICKOFF_ASSIGN_OR_RETURN(c.argv, ExpandArgv(t.argv, v));
    KICKOFF_ASSIGN_OR_RETURN(c.env, ExpandEnvironment(t.env, v));
    if (!model.empty()) {
      v.model = model;
      KICKOFF_ASSIGN_OR_RETURN(std::vector<std::string> extra, ExpandArgv(t.model_argv, v));
      c.argv.insert(c.argv.end(), extra.begin(), extra.end());
    }
    return c;
  };
  auto launch_team = [&](const char* who, const TeamSpec& t, const std::string& cwd,
                         std::unique_ptr<Process>* out) -> Status {
    Result<TeamCommand> c = team_command(t, who[0]);
    if (!c.ok()) {
      return Status::NotFound(c.status().message() + " on this worker");
    }
    return launch(who, c->argv, cwd, c->env, out);
  };
  auto connected = [&](const TeamSpec& t) {
    std::string rcl = ReadText(logs + "/incomplete.rcl", 1 << 20);
    if (rcl.find("Recv " + t.team_name + "_") != std::string::npos) {
      return true;
    }
    return ReadText(job.run_dir + "/server.stdout").find("player (" + t.team_name + " ") != std::string::npos;
  };
  auto fail_team = [&](const std::string& why) {
    rep.outcome = MatchOutcome::kTeamFailed;
    rep.detail = why;
    finish_processes();
    for (auto [who, p] : {std::pair{"server", &server}, std::pair{"left", &left}, std::pair{"right", &right}}) {
      if (*p) {
        if (auto e = (*p)->Poll()) {
          rep.exit_status[who] = e->ToString();
        }
      }
    }
  };
  if (Status s = launch_team("left", job.left, left_cwd, &left); !s.ok()) {
    rep.outcome = MatchOutcome::kSpawnFailed;
    rep.detail = "left team " + job.left.name + ": " + s.message();
    finish_processes();
    return rep;
  }
  {
    auto until = Clock::now() + options_.connect_timeout;
    bool in = false;
    while (Clock::now() < until && !cancel) {
      if (connected(job.left)) {
        in = true;
        break;
      }
      auto e = left->Poll();
      if (e && !(e->exited && e->code == 0 && job.left.detaches)) {
        fail_team("left team " + job.left.name + " exited before connecting (" + e->ToString() + ")");
        return rep;
      }
      if (e && !left->GroupAlive()) {
        fail_team("left team " + job.left.name + " left nothing running before connecting");
        return rep;
      }
      if (server->Poll()) {
        break;
      }
      std::this_thread::sleep_for(10ms);
    }
    if (!in && !cancel) {
      fail_team("left team " + job.left.name + " did not connect within " +
                std::to_string(options_.connect_timeout.count() / 1000) + " s");
      return rep;
    }
  }
  if (Status s = launch_team("right", job.right, right_cwd, &right); !s.ok()) {
    rep.outcome = MatchOutcome::kSpawnFailed;
    rep.detail = "right team " + job.right.name + ": " + s.message();
    finish_processes();
    return rep;
  }

  // 4: watch.
  enum class Stop { kNone, kServerExit, kTimeout, kStalled, kCancelled } stop = Stop::kNone;
  int64_t last_size = -1;
  auto last_growth = Clock::now();
  bool kicked_off = false;
  std::optional<int64_t> kick_off_ms;
  std::optional<ProcessExit> left_early, right_early;
  const std::string running_rcg = logs + "/incomplete.rcg";
  // The logs are compressed, and the game log summarised, while they grow.
  const std::string art = job.run_dir + "/artifacts";
  fs::create_directories(art, ec);
  analysis::SummaryBuilder streamed_summary;
  const std::vector<MatchArtifact> stream_to = StreamedLogs(job.run_dir);
  LogStream rcg_stream(running_rcg, stream_to[0].path, &streamed_summary);
  LogStream rcl_stream(logs + "/incomplete.rcl", stream_to[1].path, nullptr);
  // The executables each group runs, looked at once a second: a start
  // script's players are known only from the processes it started.
  std::map<std::string, std::set<std::string>> ran;
  auto note_executables = [&] {
    for (auto [who, p] : {std::pair{"server", &server}, std::pair{"left", &left}, std::pair{"right", &right}}) {
      for (const std::string& exe : GroupExecutables((*p)->pid())) {
        if (ran[who].insert(exe).second) {
          (void)ProgramHash(exe);  // hashed now, while the match runs, not after it
        }
      }
    }
  };
  note_executables();  // the server listens and both teams have started
  auto next_look = Clock::now() + 1s;
  while (stop == Stop::kNone) {
    rcg_stream.Pump();
    rcl_stream.Pump();
    if (Clock::now() >= next_look) {
      note_executables();
      next_look = Clock::now() + 1s;
    }
    if (cancel) {
      stop = Stop::kCancelled;
      break;
    }
    if (server->Poll()) {
      stop = Stop::kServerExit;
      break;
    }
    for (auto [p, early, detaches] : {std::tuple{&left, &left_early, job.left.detaches},
                                      std::tuple{&right, &right_early, job.right.detaches}}) {
      if (!*early) {
        if (auto e = (*p)->Poll(); e && !(e->exited && (e->code == 0 || detaches))) {
          *early = e;  // a team died while the match ran
        }
      }
    }
    const auto now = Clock::now();
    if (now - t0 > deadline) {
      stop = Stop::kTimeout;
      break;
    }
    int64_t size = FileSize(running_rcg);
    if (size != last_size) {
      last_size = size;
      last_growth = now;
      if (!kicked_off && size > 0 && ReadText(running_rcg, 65536).find("\n(show ") != std::string::npos) {
        kicked_off = true;
        kick_off_ms = NowMs();
      }
    } else if (kicked_off && now - last_growth > stall_after) {
      stop = Stop::kStalled;
      break;
    }
    std::this_thread::sleep_for(50ms);
  }
  const auto end_at = Clock::now();
  json after_exit = json::object();  // where the time between the server's exit and the result goes
  auto since_exit = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - end_at).count();
  };
  // The logs: read to their ends, their streamed copies closed, the game log
  // summarised. Once the server has exited its logs are whole, so this runs
  // while the teams leave; after any other stop, once every process is gone.
  std::string rcg, rcl;
  bool rcg_streamed = false, rcl_streamed = false;
  auto finish_logs = [&] {
    rcg = FindLog(logs, ".rcg");
    rcl = FindLog(logs, ".rcl");
    rcg_streamed = !rcg.empty() && rcg_stream.Finish(rcg).ok();
    rcl_streamed = !rcl.empty() && rcl_stream.Finish(rcl).ok();
    after_exit["logs_closed_ms"] = since_exit();
  };
  if (stop == Stop::kServerExit) {
    finish_logs();
    // Teams leave by themselves when they see the server gone, within a
    // cycle or so; what is left of them after leave_grace is stopped.
    auto until = Clock::now() + options_.leave_grace;
    while (Clock::now() < until && (left->GroupAlive() || right->GroupAlive())) {
      left->Poll();
      right->Poll();
      std::this_thread::sleep_for(5ms);
    }
    after_exit["teams_stopped"] = json::array();
    for (auto [who, p] : {std::pair{"left", &left}, std::pair{"right", &right}}) {
      if ((*p)->GroupAlive()) {
        after_exit["teams_stopped"].push_back(who);
      }
    }
  }
  after_exit["teams_left_ms"] = since_exit();
  finish_processes();
  block.reset();
  after_exit["processes_gone_ms"] = since_exit();
  if (stop != Stop::kServerExit) {
    finish_logs();
  }

  // 5: the result.
  rep.timings["started_at_ms"] = started_ms;
  if (kick_off_ms) {
    rep.timings["kick_off_at_ms"] = *kick_off_ms;
  }
  rep.timings["ended_at_ms"] = started_ms + ms_since(end_at);
  rep.timings["wall_ms"] = ms_since(end_at);
  json cpu = json::object();
  for (auto [who, p] : {std::pair{"server", &server}, std::pair{"left", &left}, std::pair{"right", &right}}) {
    if (auto e = (*p)->Poll()) {
      rep.exit_status[who] = e->ToString();
      cpu[who] = e->user_seconds + e->system_seconds;
    }
  }
  rep.provenance["cpu_seconds"] = cpu;
  const std::string server_out = ReadText(job.run_dir + "/server.stdout", 1 << 16);
  const std::string server_err = ReadText(job.run_dir + "/server.stderr", 1 << 16);
  rep.provenance["server_version"] = ValidUtf8(FirstLine(server_out));
  rep.provenance["seeds"] = SeedLines(ValidUtf8(server_out));
  rep.provenance["argv"] = argv_json;
  rep.provenance["scheduling"] = scheduling;
  if (!job.cpus.empty()) {
    rep.provenance["cpus"] = job.cpus;
  }
  rep.provenance["port"] = rep.port;
  // Per process: the program its argv named (a start script, say), then
  // every other executable its tree was seen running, each once.
  json hashes = json::object();
  for (auto [who, cwd] : {std::pair{"server", job.run_dir}, std::pair{"left", left_cwd},
                          std::pair{"right", right_cwd}}) {
    if (program_of.count(who) == 0) {
      continue;  // never started
    }
    std::vector<std::string> paths;
    if (auto exe = ResolveProgram(program_of[who], cwd, SelfDirectory()); exe.ok()) {
      paths.push_back(fs::path(*exe).lexically_normal().string());
    }
    for (const std::string& p : ran[who]) {
      if (std::find(paths.begin(), paths.end(), p) == paths.end()) {
        paths.push_back(p);
      }
    }
    hashes[who] = json::array();
    for (const std::string& p : paths) {
      if (auto d = ProgramHash(p); d.ok()) {
        hashes[who].push_back({{"path", p}, {"sha256", *d}});
      }
    }
  }
  rep.provenance["programs"] = hashes;

  analysis::MatchSummary summary;
  bool have_log = false;
  std::string log_error;  // why the game log could not be read
  // The streamed copies count when they are the final logs read to their ends.
  rep.provenance["streamed_logs"] = {{"rcg", rcg_streamed}, {"rcl", rcl_streamed}};
  if (!rcg.empty()) {
    auto s = rcg_streamed ? Result<analysis::MatchSummary>(streamed_summary.summary()) : analysis::SummarizeRcg(rcg);
    if (s.ok()) {
      summary = *s;
      have_log = true;
      rep.have_score = true;
      rep.left_score = summary.left_score;
      rep.right_score = summary.right_score;
      if (summary.has_penalties) {
        rep.left_penalty = summary.left_pen_scored;
        rep.right_penalty = summary.right_pen_scored;
      }
      rep.validity = {{"present_at_kick_off", summary.present_at_start},
                      {"present_at_end", summary.present_at_end},
                      {"fewest_present", summary.min_present},
                      {"time_over", summary.time_over},
                      {"last_cycle", summary.last_time},
                      {"shows", summary.shows},
                      {"kicks", summary.kicks},
                      {"tackles", summary.tackles},
                      {"catches", summary.catches},
                      {"damaged_lines", summary.damaged_lines}};
    } else {
      log_error = s.status().message();
      rep.validity["log_error"] = log_error;
    }
  }
  after_exit["summarised_ms"] = since_exit();
  if (auto csv = CsvScore(job.run_dir + "/results.csv"); csv && have_log) {
    rep.validity["csv_agrees"] = csv->first == summary.left_score && csv->second == summary.right_score;
  }

  auto exited_ok = [&](std::unique_ptr<Process>& p) {
    auto e = p->Poll();
    return e && e->exited && e->code == 0;
  };
  if (stop == Stop::kCancelled) {
    rep.outcome = MatchOutcome::kCancelled;
    rep.detail = "cancelled";
  } else if (stop == Stop::kTimeout) {
    rep.outcome = MatchOutcome::kTimeout;
    rep.detail = "no result within the deadline of " + std::to_string(deadline.count()) + " s";
  } else if (stop == Stop::kStalled) {
    rep.outcome = MatchOutcome::kStalled;
    rep.detail = "the game log did not grow for " + std::to_string(stall_after.count()) + " s";
  } else if (server_err.find("Waiting too long for clients") != std::string::npos) {
    rep.outcome = MatchOutcome::kTeamFailed;
    rep.detail = "a team stopped answering: the server ended the match at cycle " +
                 std::to_string(summary.last_time);
  } else if (left_early || right_early) {
    rep.outcome = MatchOutcome::kTeamFailed;
    rep.detail = std::string(left_early ? "left team " + job.left.name : "right team " + job.right.name) +
                 " died during the match (" + (left_early ? left_early : right_early)->ToString() + ")";
  } else if (!exited_ok(server)) {
    rep.outcome = MatchOutcome::kServerFailed;
    rep.detail = "the server ended with " + server->Poll()->ToString();
  } else if (!have_log) {
    rep.outcome = MatchOutcome::kServerFailed;
    rep.detail = rcg.empty() ? "no game log" : log_error.empty() ? "unreadable game log" : log_error;
  } else if (!summary.time_over) {
    rep.outcome = MatchOutcome::kServerFailed;
    rep.detail = "the server stopped at cycle " + std::to_string(summary.last_time) + " without time_over";
  } else if (summary.present_at_start[0] < 11 || summary.present_at_start[1] < 11 ||
             summary.present_at_end[0] < 11 || summary.present_at_end[1] < 11) {
    rep.outcome = MatchOutcome::kInvalid;
    rep.detail = "players present at kick-off " + std::to_string(summary.present_at_start[0]) + "+" +
                 std::to_string(summary.present_at_start[1]) + ", at the end " +
                 std::to_string(summary.present_at_end[0]) + "+" + std::to_string(summary.present_at_end[1]);
  } else {
    rep.outcome = MatchOutcome::kCompleted;
  }

  // Artifacts: the logs compressed, and every process's output. Logs that
  // were not streamed are compressed now, both at once.
  std::vector<std::pair<std::string, std::string>> logs_to_pack;
  for (auto [src, name] : {std::pair{rcg, "game.rcg.gz"}, std::pair{rcl, "text.rcl.gz"}}) {
    const bool streamed = name[0] == 'g' ? rcg_streamed : rcl_streamed;
    if (streamed) {
      rep.artifacts.push_back({name, art + "/" + name, true});
    } else if (!src.empty()) {
      logs_to_pack.emplace_back(src, name);
    }
  }
  std::vector<Status> packed(logs_to_pack.size());
  {
    std::vector<std::thread> threads;
    for (size_t i = 0; i < logs_to_pack.size(); ++i) {
      threads.emplace_back([&, i] { packed[i] = GzipTo(logs_to_pack[i].first, art + "/" + logs_to_pack[i].second); });
    }
    for (auto& t : threads) {
      t.join();
    }
  }
  for (size_t i = 0; i < logs_to_pack.size(); ++i) {
    if (packed[i].ok()) {
      rep.artifacts.push_back({logs_to_pack[i].second, art + "/" + logs_to_pack[i].second});
    } else {
      rep.provenance["artifact_errors"].push_back(packed[i].message());
    }
  }
  for (const char* who : {"server", "left", "right"}) {
    for (const char* stream : {"stdout", "stderr"}) {
      std::string p = job.run_dir + "/" + who + "." + stream;
      if (fs::exists(p) && fs::file_size(p, ec) > 0) {  // an empty output is no evidence
        rep.artifacts.push_back({std::string(who) + "." + stream, p});
      }
    }
  }
  after_exit["packed_ms"] = since_exit();
  rep.timings["after_exit"] = after_exit;
  return rep;
}

}  // namespace kickoff::worker
