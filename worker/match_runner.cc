#include "worker/match_runner.h"

#include <algorithm>
#include <string>

#include "worker/match_run.h"

namespace kickoff::worker {
namespace {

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

}  // namespace

ServerOptions MatchRunner::EffectiveOptions(const MatchJob& job) {
  ServerOptions o = job.server.options;
  for (const auto* src :
       {&job.batch_options, &job.left.server_options, &job.right.server_options}) {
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
  const double step =
      OptInt(o, "server::simulator_step", 100) / 1000.0 *
      static_cast<double>(std::max<int64_t>(1, OptInt(o, "server::slow_down_factor", 1)));
  const int64_t half = OptInt(o, "server::half_time", 300);
  const int64_t halves = OptInt(o, "server::nr_normal_halfs", 2);
  const int64_t extra = OptInt(o, "server::nr_extra_halfs", 2);
  const int64_t extra_half = OptInt(o, "server::extra_half_time", 100);
  double cycles =
      static_cast<double>(std::max<int64_t>(half, 0) * halves + extra_half * extra) * 10.0;
  if (OptBool(o, "server::penalty_shoot_outs", true)) {
    cycles += 3000;  // a long shoot-out
  }
  // Waits are counted in steps; before kick-off a synch step lasts 50 ms.
  const double pre_step = synch ? 0.05 : step;
  const double waits =
      static_cast<double>(OptInt(o, "server::connect_wait", 300)) * pre_step +
      static_cast<double>(OptInt(o, "server::kick_off_wait", 100) * (halves + extra)) * pre_step +
      static_cast<double>(OptInt(o, "server::game_over_wait", 100)) * step;
  // Synch mode is as fast as the teams; allow the normal-mode pace anyway.
  return std::chrono::seconds(static_cast<int64_t>(cycles * step + waits) + 60);
}

std::vector<MatchArtifact> StreamedLogs(const std::string& run_dir) {
  return {{"game.rcg.gz", run_dir + "/artifacts/game.rcg.gz"},
          {"text.rcl.gz", run_dir + "/artifacts/text.rcl.gz"}};
}

MatchReport MatchRunner::Run(const MatchJob& job, const std::atomic<bool>& cancel) {
  return MatchRun(job, options_, launcher_, ports_, reaper_, clock_, cancel).Run();
}

}  // namespace kickoff::worker
