#include <algorithm>
#include <filesystem>
#include <thread>

#include "core/utf8.h"
#include "worker/match_run.h"
#include "worker/run_files.h"

namespace kickoff::worker {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

// 5: what the match leaves: timings, exits, provenance, the game log.
OutcomeEvidence MatchRun::CollectEvidence(StopReason stop) {
  rep_.timings["started_at_ms"] = started_ms_;
  if (kick_off_ms_) {
    rep_.timings["kick_off_at_ms"] = *kick_off_ms_;
  }
  rep_.timings["ended_at_ms"] = started_ms_ + MsSince(end_at_);
  rep_.timings["wall_ms"] = MsSince(end_at_);
  OutcomeEvidence e;
  e.stop = stop;
  e.deadline = deadline_;
  e.stall_after = stall_after_;
  e.left_team = job_.left.name;
  e.right_team = job_.right.name;
  e.left_died = left_died_;
  e.right_died = right_died_;
  e.server_exit = server_->Poll();
  json cpu = json::object();
  for (auto [who, p] : Named()) {
    if (std::optional<ProcessExit> x = p->Poll()) {
      rep_.exit_status[who] = x->ToString();
      cpu[who] = x->user_seconds + x->system_seconds;
    }
  }
  rep_.provenance["cpu_seconds"] = cpu;
  e.server_stderr = ReadTail(job_.run_dir + "/server.stderr", 1 << 16);
  RecordProvenance();
  ReadGameLog(e);
  return e;
}

void MatchRun::RecordProvenance() {
  const std::string server_out = ValidUtf8(ReadTail(job_.run_dir + "/server.stdout", 1 << 16));
  rep_.provenance["server_version"] = FirstLine(server_out);
  rep_.provenance["seeds"] = SeedLines(server_out);
  rep_.provenance["argv"] = argv_json_;
  rep_.provenance["scheduling"] = scheduling_;
  if (!job_.cpus.empty()) {
    rep_.provenance["cpus"] = job_.cpus;
  }
  rep_.provenance["port"] = rep_.port;
  // Per process: the program its argv named (a start script, say), then
  // every other executable its tree was seen running, each once.
  json hashes = json::object();
  for (auto [who, cwd] : {std::pair{"server", job_.run_dir}, std::pair{"left", cwds_[0]},
                          std::pair{"right", cwds_[1]}}) {
    if (program_of_.count(who) == 0) {
      continue;  // never started
    }
    std::vector<std::string> paths;
    if (auto exe = ResolveProgram(program_of_[who], cwd, SelfDirectory()); exe.ok()) {
      paths.push_back(fs::path(*exe).lexically_normal().string());
    }
    for (const std::string& p : ran_[who]) {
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
  rep_.provenance["programs"] = hashes;
}

// The score and the validity evidence, from the game log (the summary made
// while it streamed when the streamed copy is the final log).
void MatchRun::ReadGameLog(OutcomeEvidence& e) {
  rep_.provenance["streamed_logs"] = {{"rcg", rcg_streamed_}, {"rcl", rcl_streamed_}};
  e.have_game_log = !rcg_.empty();
  if (e.have_game_log) {
    Result<analysis::MatchSummary> s =
        rcg_streamed_ ? Result<analysis::MatchSummary>(streamed_summary_.summary())
                      : analysis::SummarizeRcg(rcg_);
    if (s.ok()) {
      e.summary = *s;
    } else {
      e.log_error = s.status().message();
      rep_.validity["log_error"] = e.log_error;
    }
  }
  after_exit_["summarised_ms"] = MsSinceEnd();
  if (!e.summary) {
    return;
  }
  const analysis::MatchSummary& summary = *e.summary;
  rep_.have_score = true;
  rep_.left_score = summary.left_score;
  rep_.right_score = summary.right_score;
  if (summary.has_penalties) {
    rep_.left_penalty = summary.left_pen_scored;
    rep_.right_penalty = summary.right_pen_scored;
  }
  rep_.validity = {{"present_at_kick_off", summary.present_at_start},
                   {"present_at_end", summary.present_at_end},
                   {"fewest_present", summary.min_present},
                   {"time_over", summary.time_over},
                   {"last_cycle", summary.last_time},
                   {"shows", summary.shows},
                   {"kicks", summary.kicks},
                   {"tackles", summary.tackles},
                   {"catches", summary.catches},
                   {"damaged_lines", summary.damaged_lines}};
  if (auto csv = CsvScore(job_.run_dir + "/results.csv")) {
    const bool agrees = csv->first == summary.left_score && csv->second == summary.right_score;
    rep_.validity["csv_agrees"] = agrees;
  }
}

// Artifacts: the logs compressed, and every process's output. Logs that were
// not streamed are compressed now, both at once.
void MatchRun::PackArtifacts() {
  std::vector<std::pair<std::string, std::string>> to_pack;
  for (auto [src, name, streamed] : {std::tuple{rcg_, "game.rcg.gz", rcg_streamed_},
                                     std::tuple{rcl_, "text.rcl.gz", rcl_streamed_}}) {
    if (streamed) {
      rep_.artifacts.push_back({name, art_ + "/" + name, true});
    } else if (!src.empty()) {
      to_pack.emplace_back(src, name);
    }
  }
  std::vector<Status> packed(to_pack.size());
  {
    std::vector<std::thread> threads;
    for (size_t i = 0; i < to_pack.size(); ++i) {
      threads.emplace_back(
          [&, i] { packed[i] = GzipTo(to_pack[i].first, art_ + "/" + to_pack[i].second); });
    }
    for (auto& t : threads) {
      t.join();
    }
  }
  for (size_t i = 0; i < to_pack.size(); ++i) {
    if (packed[i].ok()) {
      rep_.artifacts.push_back({to_pack[i].second, art_ + "/" + to_pack[i].second});
    } else {
      rep_.provenance["artifact_errors"].push_back(packed[i].message());
    }
  }
  std::error_code ec;
  for (const char* who : {"server", "left", "right"}) {
    for (const char* stream : {"stdout", "stderr"}) {
      const std::string p = job_.run_dir + "/" + who + "." + stream;
      if (fs::exists(p, ec) && fs::file_size(p, ec) > 0) {  // an empty output is no evidence
        rep_.artifacts.push_back({std::string(who) + "." + stream, p});
      }
    }
  }
  after_exit_["packed_ms"] = MsSinceEnd();
  rep_.timings["after_exit"] = after_exit_;
}

}  // namespace kickoff::worker
