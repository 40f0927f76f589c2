// The match executor (task_executors.h).
#include <spdlog/spdlog.h>

#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "client/routes.h"
#include "core/clock.h"
#include "core/names.h"
#include "core/utf8.h"
#include "worker/delivery.h"
#include "worker/host.h"
#include "worker/task_executors.h"

namespace kickoff::worker {
namespace {

namespace fs = std::filesystem;

// The last at most n bytes of a process's output, as valid UTF-8 (whatever
// the team's locale wrote) cut on a character boundary, read from the end of
// the file however large it is.
std::string Tail(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    return "";
  }
  const std::streamoff size = in.tellg();
  const std::streamoff want = static_cast<std::streamoff>(n) + 3;  // a character cut at the front
  const std::streamoff start = size > want ? size - want : 0;
  in.seekg(start);
  std::string s(static_cast<size_t>(size - start), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return Utf8Tail(s, n);
}

bool IsFailure(MatchOutcome o) {
  return o != MatchOutcome::kCompleted && o != MatchOutcome::kInvalid;
}

// The match's logs, sent in parts while they grow, from a thread of their
// own on its own connection, until Stop() (or the end of its scope: a
// thread still joinable then would end the worker).
class LogParts {
 public:
  LogParts(const TaskEnv& env, const RunningTask& task) {
    if (!env.options.artifact_root.empty()) {
      return;  // the logs are written into the shared root after the match
    }
    for (const MatchArtifact& log : StreamedLogs(task.run_dir)) {
      parts_[log.name] = std::make_unique<GrowingUpload>(
          log.path, client::routes::ArtifactPut{task.id, log.name, task.attempt_id},
          env.options.part_bytes);
    }
    if (env.options.part_bytes > 0) {
      sender_ = std::thread([this, &env] { Send(env.connect, env.options.part_period); });
    }
  }
  ~LogParts() { Stop(); }
  LogParts(const LogParts&) = delete;
  LogParts& operator=(const LogParts&) = delete;

  void Stop() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      over_ = true;
    }
    cv_.notify_all();
    if (sender_.joinable()) {
      sender_.join();
    }
  }
  // The parts of a streamed log (null for any other artifact). After Stop().
  GrowingUpload* Of(const MatchArtifact& a) {
    auto it = a.streamed ? parts_.find(a.name) : parts_.end();
    return it == parts_.end() ? nullptr : it->second.get();
  }

 private:
  void Send(const client::ApiFactory& connect, std::chrono::milliseconds period) {
    std::unique_ptr<client::CoordinatorApi> own_connection = connect();
    client::CoordinatorApi& own = *own_connection;
    std::unique_lock<std::mutex> lock(mu_);
    while (!cv_.wait_for(lock, period, [&] { return over_; })) {
      lock.unlock();
      for (auto& [name, part] : parts_) {
        part->SendPart(own);
      }
      lock.lock();
    }
  }

  std::map<std::string, std::unique_ptr<GrowingUpload>> parts_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool over_ = false;
  std::thread sender_;
};

// The match's job with the models its teams play with downloaded (artifacts
// of the batch's train tasks), on the slot's CPUs; else why not.
Result<MatchJob> PrepareJob(client::CoordinatorApi& api, const TaskEnv& env,
                            const RunningTask& task, const nlohmann::json& payload) {
  Result<msg::MatchPayload> read = msg::MatchPayload::FromJson(payload, "payload");
  if (!read.ok()) {
    return Status::InvalidArgument("bad task payload: " + read.status().message());
  }
  MatchJob job = MatchJobOf(*read, task.run_dir);
  if (!read->models.empty()) {
    std::error_code ec;
    fs::create_directories(task.run_dir + "/models", ec);
  }
  for (const auto& [team, ref] : read->models) {
    const std::string path = task.run_dir + "/models/" + team + "." + ref.artifact;
    Result<std::string> got = FetchArtifact(api, env.options, ref.task, ref.artifact, path);
    if (!got.ok()) {
      return Status::Unavailable("download of the model " + ref.artifact + " of task " +
                                 std::to_string(ref.task) + ": " + got.status().message());
    }
    (job.match.left == team ? job.left_model : job.right_model) = *got;
  }
  if (env.options.pin_cpus && job.server.pin_cpus) {
    job.cpus = SlotCpus(AllowedCpus(), env.options.slots, task.slot);
  }
  return job;
}

// What the coordinator stores of the match.
msg::MatchResult ResultOf(const MatchReport& rep, const WorkerOptions& options,
                          const std::string& run_dir) {
  msg::MatchResult result;
  result.outcome = rep.outcome;
  result.validity = rep.validity;
  result.timings = rep.timings;
  result.provenance = rep.provenance;
  result.provenance["worker"] = options.name;  // which worker, on which host, played it
  result.provenance["host"] = HostName();
  result.exit_status = rep.exit_status;
  if (rep.have_score) {
    result.left_score = rep.left_score;
    result.right_score = rep.right_score;
  }
  if (rep.left_penalty && rep.right_penalty) {
    result.left_penalty = *rep.left_penalty;
    result.right_penalty = *rep.right_penalty;
  }
  if (!rep.detail.empty()) {
    result.provenance["detail"] = ValidUtf8(rep.detail);
  }
  if (IsFailure(rep.outcome)) {
    for (const char* who : {"server", "left", "right"}) {
      result.provenance["stderr_tail"][who] = Tail(run_dir + "/" + who + ".stderr", 2048);
    }
  }
  return result;
}

// Up to three deliveries at once (uploads or writes into the shared root),
// each on its own connection; added to `done` in order, up to the first
// that failed.
Status DeliverArtifacts(const TaskEnv& env, const RunningTask& task, const MatchReport& rep,
                        LogParts& parts, msg::Completion& done) {
  std::vector<Status> status(rep.artifacts.size());
  std::vector<msg::Completion> delivered(rep.artifacts.size());
  std::atomic<size_t> next{0};
  auto deliverer = [&] {
    std::unique_ptr<client::CoordinatorApi> own = env.connect();
    for (size_t i; (i = next++) < rep.artifacts.size();) {
      const MatchArtifact& a = rep.artifacts[i];
      // A log written again after the match is not the file the parts came from.
      status[i] =
          DeliverArtifact(*own, env.options, task, a.name, a.path, delivered[i], parts.Of(a));
    }
  };
  std::vector<std::thread> threads;
  for (size_t t = 0; t < std::min<size_t>(3, rep.artifacts.size()); ++t) {
    threads.emplace_back(deliverer);
  }
  for (auto& t : threads) {
    t.join();
  }
  for (size_t i = 0; i < status.size(); ++i) {
    if (!status[i].ok()) {
      spdlog::warn("worker {}: task {}: {}", env.options.name, task.id, status[i].message());
      return status[i];
    }
    const msg::Completion& d = delivered[i];
    done.artifacts.insert(done.artifacts.end(), d.artifacts.begin(), d.artifacts.end());
    done.shared_artifacts.insert(done.shared_artifacts.end(), d.shared_artifacts.begin(),
                                 d.shared_artifacts.end());
  }
  return Status::Ok();
}

}  // namespace

MatchJob MatchJobOf(const msg::MatchPayload& payload, const std::string& run_dir) {
  MatchJob job;
  job.match = payload.match;
  job.left = payload.left;
  job.right = payload.right;
  job.server = payload.server;
  job.batch_options = payload.batch_options;
  job.limits = payload.limits;
  job.run_dir = run_dir;
  return job;
}

void RunMatchTask(const TaskEnv& env, RunningTask& task, const nlohmann::json& payload) {
  const int64_t leased_at = NowMs();
  std::unique_ptr<client::CoordinatorApi> connection = env.connect();
  client::CoordinatorApi& api = *connection;
  Result<MatchJob> job = PrepareJob(api, env, task, payload);
  if (!job.ok()) {
    SendCompletion(api, env.options, task,
                   {task.attempt_id, false, job.status().message(), {}, std::nullopt, {}});
    return;
  }
  MatchRunner runner(env.launcher, env.ports, env.reaper, env.options.runner, *env.options.clock);
  LogParts parts(env, task);
  MatchReport rep = runner.Run(*job, task.cancel);
  parts.Stop();
  // A match that failed while the worker was told to give its leases back
  // (under a batch scheduler, its processes got the same SIGTERM) is not
  // the match's failure: it runs again elsewhere.
  const bool failed = IsFailure(rep.outcome);
  if (rep.outcome == MatchOutcome::kCancelled || (task.released_on_stop && failed)) {
    GiveBackOnStop(api, env.options, task);
    return;
  }
  rep.timings["leased_at_ms"] = leased_at;
  msg::MatchResult result = ResultOf(rep, env.options, task.run_dir);
  msg::Completion delivered;
  Status uploads;
  const auto upload_start = std::chrono::steady_clock::now();
  if (!failed) {
    uploads = DeliverArtifacts(env, task, rep, parts, delivered);
  }
  if (task.cancel && !uploads.ok()) {
    GiveBackOnStop(api, env.options, task);  // the uploads stopped: cancelled or given back
    return;
  }
  result.timings["uploads_ms"] = std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::steady_clock::now() - upload_start)
                                     .count();
  msg::Completion done{task.attempt_id, !failed && uploads.ok(), "", {}, result.ToJson(), {}};
  if (failed) {
    done.error = std::string(Name(rep.outcome)) + ": " + ValidUtf8(rep.detail);
  } else if (!uploads.ok()) {
    done.error = "artifact upload failed: " + uploads.message();
  } else {
    done.artifacts = std::move(delivered.artifacts);
    done.shared_artifacts = std::move(delivered.shared_artifacts);
  }
  SendCompletion(api, env.options, task, done);
}

}  // namespace kickoff::worker
