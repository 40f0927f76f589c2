// The train executor (task_executors.h).
#include <filesystem>
#include <fstream>

#include "client/routes.h"
#include "core/names.h"
#include "core/strict_json.h"
#include "worker/delivery.h"
#include "worker/task_executors.h"

namespace kickoff::worker {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Downloads the batch's shards of the job's team and level into
// run_dir/shards (or finds them in the shared root) and adds them to the job (stopping early, Ok,
// when the task is cancelled); why not when it cannot.
Status DownloadShards(client::CoordinatorApi& api, const WorkerOptions& options,
                      const RunningTask& task, int64_t batch, trainer::TrainJob& job) {
  Result<msg::DatasetList> listed = api.Datasets({job.team, std::to_string(batch), true});
  if (!listed.ok()) {
    return listed.status().WithPrefix("listing the shards");
  }
  if (!listed->shards) {
    return Status::InvalidArgument("listing the shards: the datasets: no \"shards\"");
  }
  std::error_code ec;
  fs::create_directories(task.run_dir + "/shards", ec);
  for (const msg::ShardListed& sh : *listed->shards) {
    if (sh.level != job.level || sh.sampling != job.sampling) {
      continue;
    }
    const std::string& name = sh.artifact;
    if (!IsSafeFileName(name)) {
      return Status::InvalidArgument("shard artifact name \"" + name +
                                     "\" is not a safe file name");
    }
    const std::string path = task.run_dir + "/shards/" + name;
    Result<std::string> got = FetchArtifact(api, options, sh.task, name, path);
    if (!got.ok()) {
      return got.status().WithPrefix("download of shard " + name);
    }
    job.shards.push_back(*got);
    if (task.cancel) {
      return Status::Ok();  // the caller sees the cancel
    }
  }
  return Status::Ok();
}

// The result of a training from the trainer's metrics: its sample count
// and accuracies, read strictly.
Result<msg::TrainResult> ResultOf(const std::string& model_name, const json& metrics) {
  msg::TrainResult result;
  result.artifact = model_name;
  result.metrics = metrics;
  Diagnostics diag("the trainer's metrics");
  ObjectReader r(metrics, "", diag);
  r.Int("samples", &result.samples, true);
  r.Number("top1", &result.top1, true);
  r.Number("top2", &result.top2, true);
  if (!diag.empty()) {
    return diag.ToStatus();
  }
  return result;
}

}  // namespace

trainer::TrainJob TrainJobOf(const msg::TrainPayload& payload) {
  trainer::TrainJob job;
  job.team = payload.team;
  job.level = payload.level;
  job.sampling = payload.sampling;
  job.max_samples = payload.max_samples;
  job.config.hidden.assign(payload.hidden.begin(), payload.hidden.end());
  job.config.epochs = static_cast<int>(payload.epochs);
  job.config.seed = static_cast<uint64_t>(payload.seed);
  return job;
}

void RunTrainTask(const TaskEnv& env, RunningTask& task, const json& payload) {
  std::unique_ptr<client::CoordinatorApi> connection = env.connect();
  client::CoordinatorApi& api = *connection;
  auto fail = [&](const std::string& why) { SendFailure(api, env.options, task, "train", why); };
  Result<msg::TrainPayload> parsed = msg::TrainPayload::FromJson(payload, "payload");
  if (!parsed.ok()) {
    return fail("bad task payload: " + parsed.status().message());
  }
  trainer::TrainJob job = TrainJobOf(*parsed);
  const std::string level_name(Name(job.level));
  if (Status got = DownloadShards(api, env.options, task, parsed->batch, job); !got.ok()) {
    return fail(got.message());
  }
  if (task.cancel) {
    return;
  }
  if (job.shards.empty()) {
    return fail("batch " + std::to_string(parsed->batch) + " has no " + level_name + " " +
                std::string(Name(job.sampling)) + " shards of " + job.team);
  }
  const std::string stem = trainer::ModelStem(job.team, job.level, job.sampling);
  const std::string model_name = stem + ".model";
  const std::string metrics_name = stem + ".metrics.json";
  job.model_path = task.run_dir + "/" + model_name;
  Result<json> metrics = trainer::TrainLevel(job);
  if (!metrics.ok()) {
    return fail("training: " + metrics.status().message());
  }
  Result<msg::TrainResult> result = ResultOf(model_name, *metrics);
  if (!result.ok()) {
    return fail("training: " + result.status().message());
  }
  std::ofstream(task.run_dir + "/" + metrics_name) << metrics->dump(2) << "\n";
  msg::Completion done{task.attempt_id, true, "", {}, result->ToJson(), {}};
  for (const std::string& name : {model_name, metrics_name}) {
    Status up = DeliverArtifact(api, env.options, task, name, task.run_dir + "/" + name, done);
    if (!up.ok()) {
      return fail("artifact upload failed: " + up.message());
    }
  }
  SendCompletion(api, env.options, task, done);
}

}  // namespace kickoff::worker
