// The extract executor (task_executors.h).
#include <filesystem>
#include <map>

#include "analysis/dataset_writer.h"
#include "client/routes.h"
#include "core/names.h"
#include "worker/delivery.h"
#include "worker/task_executors.h"

namespace kickoff::worker {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// What the coordinator stores of an extraction: the shards (each an
// artifact), the log's identity and the statistics of each sampling.
json ResultOf(const analysis::ExtractResult& r, const json& shards) {
  const analysis::PassStats& st = r.stats;
  json out = {{"shards", shards},
              {"log",
               {{"id", r.log_id},
                {"left", r.left},
                {"right", r.right},
                {"damaged_lines", r.damaged_lines},
                {"first_damage", r.first_damage}}},
              {"stats",
               {{"shows", st.shows},
                {"touches", st.touches},
                {"kicks", st.kicks},
                {"samples_left", st.samples[0]},
                {"samples_right", st.samples[1]},
                {"intercepted", st.intercepted},
                {"self_touches", st.self_touches},
                {"contested", st.contested},
                {"segment_ended", st.segment_ended}}}};
  if (r.possession) {
    const analysis::PossessionStats& p = *r.possession;
    out["stats"]["possession"] = {{"shows", p.shows},
                                  {"held", p.held},
                                  {"samples_left", p.samples[0]},
                                  {"samples_right", p.samples[1]},
                                  {"self_labels", p.self_labels},
                                  {"lost", p.lost},
                                  {"segment_ended", p.segment_ended}};
  }
  return out;
}

}  // namespace

void RunExtractTask(const TaskEnv& env, RunningTask& task, const json& payload) {
  std::unique_ptr<client::CoordinatorApi> connection = env.connect();
  client::CoordinatorApi& api = *connection;
  auto fail = [&](const std::string& why) { SendFailure(api, env.options, task, "extract", why); };
  Result<msg::ExtractPayload> job = msg::ExtractPayload::FromJson(payload, "payload");
  if (!job.ok()) {
    return fail("bad task payload: " + job.status().message());
  }
  std::error_code ec;
  fs::create_directories(task.run_dir, ec);
  // The log keeps its id as its file name, so that the shards carry it.
  // In the shared root, the log is read in place through a link of that name.
  const std::string log = task.run_dir + "/" + job->log_id + ".rcg.gz";
  Result<std::string> got = FetchArtifact(api, env.options, job->match_task, job->artifact, log);
  if (!got.ok()) {
    return fail("download of " + job->artifact + " of task " + std::to_string(job->match_task) +
                ": " + got.status().message());
  }
  if (*got != log) {
    fs::create_symlink(*got, log, ec);
    if (ec) {
      return fail(log + ": " + ec.message());
    }
  }
  if (task.cancel) {
    return;
  }
  analysis::ExtractOptions o;
  std::map<std::string, std::string> team_of;  // log name -> registry name
  for (const auto& t : job->teams) {
    o.teams.push_back(job->log_names[t]);
    team_of[job->log_names[t]] = t;
  }
  o.levels = job->levels;
  o.sampling = job->sampling;
  o.out_dir = task.run_dir + "/shards";
  o.gzip = true;
  Result<analysis::ExtractResult> r = analysis::ExtractLog(log, o);
  if (!r.ok()) {
    return fail("extraction: " + r.status().message());
  }
  json shards = json::array();
  msg::Completion done{task.attempt_id, true, "", {}, std::nullopt, {}};
  for (const analysis::ShardInfo& sh : r->shards) {
    const std::string name = fs::path(sh.path).filename().string();
    if (task.cancel) {
      return;
    }
    if (Status up = DeliverArtifact(api, env.options, task, name, sh.path, done); !up.ok()) {
      return fail("artifact upload failed: " + up.message());
    }
    shards.push_back({{"team", team_of[sh.team]},
                      {"level", std::string(Name(sh.level))},
                      {"sampling", std::string(Name(sh.sampling))},
                      {"artifact", name},
                      {"samples", sh.samples}});
  }
  done.result = ResultOf(*r, shards);
  SendCompletion(api, env.options, task, done);
}

}  // namespace kickoff::worker
