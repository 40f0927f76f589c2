// MatchRun: one match on a worker, phase by phase (match_runner.h's 1 to 5),
// inside the worker library: MatchRunner::Run makes one and runs it.
//
// match_run.cc has phases 1 to 4 (run directory, ports and server, teams,
// watching, stopping); match_evidence.cc phase 5 (what the match leaves:
// timings, exits, provenance, the game log, the artifacts). The outcome is
// decided by ClassifyOutcome (match_outcome.h) from the evidence.
#ifndef KICKOFF_WORKER_MATCH_RUN_H_
#define KICKOFF_WORKER_MATCH_RUN_H_

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "analysis/match_summary.h"
#include "core/clock.h"
#include "worker/log_stream.h"
#include "worker/match_outcome.h"
#include "worker/match_runner.h"

namespace kickoff::worker {

// The command line and environment of a team's start command.
struct TeamCommand {
  std::vector<std::string> argv;
  Environment env;
};

// One match. A phase that ends the match returns false, with the outcome in
// the report. Run() is called once.
class MatchRun {
 public:
  MatchRun(const MatchJob& job, const RunnerOptions& options, ProcessLauncher& launcher,
           PortAllocator& ports, GroupReaper* reaper, SteadyClock& clock,
           const std::atomic<bool>& cancel);
  MatchReport Run();

 private:
  bool Prepare();
  bool StartServer();
  enum class ServerStart { kListening, kPortTaken, kFailed };
  ServerStart StartServerOnNewBlock(std::set<int>& avoid);
  bool StartTeams();
  bool WaitUntilLeftIsIn();
  StopReason Watch();
  void NoteExecutables();
  void EndProcesses(StopReason stop);
  OutcomeEvidence CollectEvidence(StopReason stop);
  void RecordProvenance();
  void ReadGameLog(OutcomeEvidence& e);
  void PackArtifacts();

  Status Launch(const char* who, const std::vector<std::string>& argv, const std::string& cwd,
                const Environment& env, std::unique_ptr<Process>* out);
  Status LaunchTeam(const char* who, const TeamSpec& t, const std::string& cwd,
                    std::unique_ptr<Process>* out);
  Result<TeamCommand> TeamCommandOf(const TeamSpec& t, char side) const;
  bool Connected(const TeamSpec& t) const;
  // Ends the match where it is: the outcome, every process stopped.
  bool Fail(MatchOutcome outcome, std::string detail, bool with_exits = false);
  std::vector<Process*> Started() const;
  void StopProcesses();
  void FinishLogs();
  int64_t MsSince(SteadyClock::time_point t) const {
    return std::chrono::duration_cast<std::chrono::milliseconds>(t - t0_).count();
  }
  int64_t MsSinceEnd() const {
    return std::chrono::duration_cast<std::chrono::milliseconds>(clock_.Now() - end_at_).count();
  }
  // Each started process with its name.
  std::vector<std::pair<const char*, Process*>> Named() const {
    std::vector<std::pair<const char*, Process*>> v;
    for (auto [who, p] :
         {std::pair{"server", &server_}, std::pair{"left", &left_}, std::pair{"right", &right_}}) {
      if (*p) {
        v.emplace_back(who, p->get());
      }
    }
    return v;
  }

  MatchJob job_;
  const RunnerOptions& options_;
  ProcessLauncher& launcher_;
  PortAllocator& ports_;
  GroupReaper* reaper_;
  SteadyClock& clock_;
  const std::atomic<bool>& cancel_;

  MatchReport rep_;
  int64_t started_ms_ = NowMs();
  SteadyClock::time_point t0_ = clock_.Now();
  std::string conf_, logs_, art_;
  ServerOptions server_options_;
  std::chrono::seconds deadline_{0}, stall_after_{0};
  bool batch_scheduling_ = false;
  std::string server_binary_;
  Environment server_env_;
  std::string cwds_[2];  // the teams' working directories: left, right

  std::unique_ptr<PortBlock> block_;
  std::unique_ptr<Process> server_, left_, right_;
  nlohmann::json argv_json_ = nlohmann::json::object();
  nlohmann::json scheduling_ = nlohmann::json::object();  // the policy each process got
  std::map<std::string, std::string> program_of_;         // who -> argv[0]
  // The executables each group was seen running: a start script's players
  // are known only from the processes it started.
  std::map<std::string, std::set<std::string>> ran_;

  // While the match runs: the logs compressed and the game log summarised.
  analysis::SummaryBuilder streamed_summary_;
  std::unique_ptr<LogStream> rcg_stream_, rcl_stream_;
  std::optional<int64_t> kick_off_ms_;
  std::optional<ProcessExit> left_died_, right_died_;
  SteadyClock::time_point end_at_;
  nlohmann::json after_exit_ =
      nlohmann::json::object();  // where the time between the server's exit and the result goes
  std::string rcg_, rcl_;        // the final logs
  bool rcg_streamed_ = false, rcl_streamed_ = false;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_MATCH_RUN_H_
