// The Coordinator's side of the shared artifact root (shared_root.h): a
// completion's files checked and recorded where they are, the directories
// of attempts that can no longer complete removed, and the digests checked
// on the verifier's thread (artifact_verifier.h).
#include <spdlog/spdlog.h>

#include "core/artifact_root.h"
#include "core/failpoint.h"
#include "core/names.h"
#include "orchestrator/coordinator.h"

namespace kickoff::orchestrator {

Status Coordinator::AdoptArtifacts(const db::TaskRow& task, const msg::Completion& in,
                                   db::Completion& c, int64_t now_ms) {
  // The files the attempt wrote into the shared root are checked first, so
  // that a refusal leaves its uploads staged for another try.
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ArtifactRow> shared, CheckShared(task, in, now_ms));
  KICKOFF_FAILPOINT("kickoffd.complete.shared_checked");
  KICKOFF_ASSIGN_OR_RETURN(c.artifacts,
                           staging_.Ready(task.id, c.attempt_id, in.artifacts, now_ms));
  c.artifacts.insert(c.artifacts.end(), shared.begin(), shared.end());
  // Shards and models name their artifact; they are stored with its path.
  auto stored_path = [&c](const std::string& name) {
    for (const db::ArtifactRow& a : c.artifacts) {
      if (a.name == name) {
        return a.path;
      }
    }
    return name;  // not an artifact: the results' readers refused it already
  };
  for (db::ShardRow& sh : c.shards) {
    sh.path = stored_path(sh.path);
  }
  for (db::ModelRow& m : c.models) {
    m.path = stored_path(m.path);
  }
  return Status::Ok();
}

void Coordinator::ArtifactsStored(const db::TaskRow& task, const msg::Completion& in,
                                  const db::Completion& c, TaskState next) {
  if (next == TaskState::kDone) {
    if (Status st = staging_.Adopt(task.id, c.attempt_id, in.artifacts); !st.ok()) {
      // The rows are committed and name the files: the staged ones stay, and
      // the next start finishes the move (ArtifactStaging::RollForward).
      spdlog::error("task {}: the stored artifacts could not be moved into place: {}", task.id,
                    st.ToString());
      return;
    }
  }
  KICKOFF_FAILPOINT_VOID("kickoffd.complete.adopted_all");
  staging_.Clear(task.id);
  if (!shared_) {
    return;
  }
  shared_->DropStale(task.batch_id, task.id, SharedKeep());
  for (const db::ArtifactRow& a : c.artifacts) {
    if (next == TaskState::kDone && a.location == "shared") {
      QueueVerification(a);
    }
  }
}

Result<std::vector<db::ArtifactRow>> Coordinator::CheckShared(const db::TaskRow& task,
                                                              const msg::Completion& in,
                                                              int64_t now_ms) {
  std::vector<db::ArtifactRow> rows;
  if (in.shared_artifacts.empty()) {
    return rows;
  }
  if (!shared_) {
    return Status::InvalidArgument(
        "body: /shared_artifacts: this kickoffd runs without --artifact-root; upload the "
        "artifacts instead (PUT /v1/tasks/ID/artifacts/NAME)");
  }
  for (size_t i = 0; i < in.shared_artifacts.size(); ++i) {
    Result<db::ArtifactRow> row =
        shared_->Check(in.shared_artifacts[i], i, task.batch_id, task.id, in.attempt_id, now_ms);
    if (!row.ok()) {
      return row.status().WithPrefix("body");
    }
    rows.push_back(*std::move(row));
  }
  return rows;
}

SharedRoot::Keep Coordinator::SharedKeep() {
  return [this](int64_t batch, int64_t task_id) -> std::optional<std::set<std::string>> {
    Result<db::TaskRow> t = store_->GetTask(task_id);
    if (!t.ok() || t->batch_id != batch) {
      return std::nullopt;  // not this queue's task: not ours to remove
    }
    Result<std::vector<db::ArtifactRow>> arts = store_->ListArtifacts(task_id);
    if (!arts.ok()) {
      return std::nullopt;
    }
    std::set<std::string> keep;
    if (t->state == TaskState::kLeased) {
      keep.insert(t->attempt_id.value_or(""));
    }
    for (const db::ArtifactRow& a : *arts) {
      if (a.location != "shared") {
        continue;
      }
      if (std::optional<artifact_root::Parsed> p = artifact_root::Parse(a.path)) {
        keep.insert(p->attempt_id);
      }
    }
    return keep;
  };
}

void Coordinator::DropStaleShared(int64_t task_id) {
  if (!shared_) {
    return;
  }
  if (Result<db::TaskRow> t = store_->GetTask(task_id); t.ok()) {
    shared_->DropStale(t->batch_id, task_id, SharedKeep());
  }
}

void Coordinator::QueueVerification(const db::ArtifactRow& row) {
  ++shared_counters_.recorded;
  if (verifier_ && shared_) {
    verifier_->Submit({row.task_id, row.name, row.path, row.size, row.sha256});
  }
}

void Coordinator::StartVerifier(Post post) {
  if (!shared_ || read_only_ || verifier_) {
    return;
  }
  verifier_ = std::make_unique<ArtifactVerifier>(
      shared_->fd(),
      [this, post = std::move(post)](ArtifactVerifier::Outcome outcome) {
        post([this, outcome = std::move(outcome)] { RecordVerification(outcome); });
      },
      options_.max_verify_queue);
  // What an earlier run recorded and did not get to hash.
  Result<std::vector<db::ArtifactRow>> left =
      store_->ListUnverified(static_cast<int64_t>(options_.max_verify_queue));
  if (!left.ok()) {
    spdlog::warn("kickoffd: the shared artifacts left to verify cannot be listed: {}",
                 left.status().message());
    return;
  }
  for (const db::ArtifactRow& a : *left) {
    verifier_->Submit({a.task_id, a.name, a.path, a.size, a.sha256});
  }
}

void Coordinator::StopVerifier() {
  if (verifier_) {
    verifier_->Stop();
  }
}

void Coordinator::RecordVerification(const ArtifactVerifier::Outcome& outcome) {
  const ArtifactVerifier::Job& job = outcome.job;
  if (outcome.verified.empty()) {
    ++shared_counters_.unreadable;
    spdlog::warn("kickoffd: artifact {} of task {} cannot be verified: {}", job.name, job.task_id,
                 outcome.detail);
    return;
  }
  ++(outcome.verified == "digest" ? shared_counters_.digest : shared_counters_.mismatch);
  if (outcome.verified == "mismatch") {
    spdlog::error("kickoffd: artifact {} of task {} does not have its recorded sha256: {}",
                  job.name, job.task_id, outcome.detail);
  }
  KICKOFF_FAILPOINT_VOID("kickoffd.verifier.before_record");
  if (Status st = store_->SetVerified(job.task_id, job.name, outcome.verified); !st.ok()) {
    spdlog::warn("kickoffd: the check of artifact {} of task {} cannot be recorded: {}", job.name,
                 job.task_id, st.message());
  }
}

Result<rooted::Opened> Coordinator::OpenArtifact(int64_t task_id, const std::string& name) {
  if (!IsSafeFileName(name)) {
    return Status::InvalidArgument("artifact name \"" + name + "\" is not allowed");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ArtifactRow> arts, store_->ListArtifacts(task_id));
  for (const db::ArtifactRow& a : arts) {
    if (a.name != name) {
      continue;
    }
    const std::string what = "artifact " + name + " of task " + std::to_string(task_id);
    const bool shared = a.location == "shared";
    const std::string where = shared ? " in the shared artifact root" : " in the data directory";
    if (a.verified == "mismatch") {
      return Status::FailedPrecondition(what + " (" + a.path + where +
                                        ") no longer has its recorded sha256 " + a.sha256);
    }
    if (shared && !shared_) {
      return Status::FailedPrecondition(what + " is in the shared artifact root (" + a.path +
                                        "), and this kickoffd runs without --artifact-root");
    }
    Result<rooted::Opened> f = Status::Internal("unopened");
    if (shared) {
      f = shared_->Open(a.path, a.size);
    } else if (Result<rooted::Fd> data = rooted::OpenRoot(dir_.root(), "the data directory");
               data.ok()) {
      f = rooted::OpenFile(*data, a.path, a.size);
    } else {
      f = data.status();
    }
    if (f.ok()) {
      return f;
    }
    if (f.status().code() == StatusCode::kNotFound) {
      return Status::NotFound(what + " is recorded, but its file is gone: " + f.status().message() +
                              where);
    }
    if (f.status().code() == StatusCode::kFailedPrecondition && !read_only_) {
      spdlog::error("kickoffd: {} is damaged: {}{}; recorded as not matching", what,
                    f.status().message(), where);
      (void)store_->SetVerified(task_id, name, "mismatch");
    }
    return f.status().WithPrefix(what + where + " is not its recorded file");
  }
  return Status::NotFound("task " + std::to_string(task_id) + " has no artifact " + name);
}

Result<msg::ArtifactInfo> Coordinator::ArtifactInfo(int64_t task_id, const std::string& name) {
  if (!IsSafeFileName(name)) {
    return Status::InvalidArgument("artifact name \"" + name + "\" is not allowed");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ArtifactRow> arts, store_->ListArtifacts(task_id));
  for (const db::ArtifactRow& a : arts) {
    if (a.name == name) {
      return msg::ArtifactInfo{
          a.name, a.size, a.sha256, a.location, a.location == "shared" ? a.path : "", a.verified};
    }
  }
  return Status::NotFound("task " + std::to_string(task_id) + " has no artifact " + name);
}

void Coordinator::SharedMetrics(std::ostream& out) {
  if (!shared_) {
    return;
  }
  const ArtifactVerifier::Counters v =
      verifier_ ? verifier_->counters() : ArtifactVerifier::Counters{};
  out << "# HELP kickoff_shared_artifacts_recorded_total Artifacts recorded in the shared root "
         "since start.\n# TYPE kickoff_shared_artifacts_recorded_total counter\n"
      << "kickoff_shared_artifacts_recorded_total " << shared_counters_.recorded << "\n"
      << "# HELP kickoff_shared_artifacts_verified_total Shared artifacts hashed since start, by "
         "what was found.\n# TYPE kickoff_shared_artifacts_verified_total counter\n"
      << "kickoff_shared_artifacts_verified_total{result=\"digest\"} " << shared_counters_.digest
      << "\n"
      << "kickoff_shared_artifacts_verified_total{result=\"mismatch\"} "
      << shared_counters_.mismatch << "\n"
      << "kickoff_shared_artifacts_verified_total{result=\"unreadable\"} "
      << shared_counters_.unreadable << "\n"
      << "# HELP kickoff_shared_verify_queue Shared artifacts waiting to be hashed.\n"
         "# TYPE kickoff_shared_verify_queue gauge\n"
      << "kickoff_shared_verify_queue " << v.queued << "\n"
      << "# HELP kickoff_shared_verify_dropped_total Shared artifacts not queued for hashing "
         "(queue full; checked at the next start).\n"
         "# TYPE kickoff_shared_verify_dropped_total counter\n"
      << "kickoff_shared_verify_dropped_total " << v.dropped << "\n"
      << "# HELP kickoff_shared_attempts_dropped_total Attempts whose directories in the shared "
         "root were removed because they can no longer complete.\n"
         "# TYPE kickoff_shared_attempts_dropped_total counter\n"
      << "kickoff_shared_attempts_dropped_total " << shared_->attempts_dropped() << "\n";
}

}  // namespace kickoff::orchestrator
