#include "worker/delivery.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "client/routes.h"
#include "core/artifact_root.h"
#include "core/durable.h"
#include "core/failpoint.h"
#include "core/sha256.h"

namespace kickoff::worker {
namespace {

using namespace std::chrono_literals;

// Retries of a delivery while the coordinator cannot be reached: backoff
// from 200 ms doubling up to 5 s, until the task is cancelled (its lease is
// gone, or the worker is told to give its leases back) or `retry_for` passes,
// both measured on the worker's clock. The wait is slept in steps of at most
// 50 ms, so that a cancellation ends it within one.
class Retry {
 public:
  Retry(const std::atomic<bool>& cancel, const WorkerOptions& options)
      : cancel_(cancel), clock_(*options.clock), deadline_(clock_.Now() + options.retry_for) {}
  // Waits before the next try; false when there is none.
  bool Wait() {
    const auto until = clock_.Now() + backoff_;
    while (clock_.Now() < until) {
      if (cancel_ || clock_.Now() >= deadline_) {
        return false;
      }
      clock_.SleepFor(std::min<std::chrono::milliseconds>(backoff_, 50ms));
    }
    backoff_ = std::min<std::chrono::milliseconds>(backoff_ * 2, 5s);
    return !cancel_;
  }

 private:
  const std::atomic<bool>& cancel_;
  SteadyClock& clock_;
  SteadyClock::time_point deadline_;
  std::chrono::milliseconds backoff_{200};
};

// Where the upload stands on the coordinator: the offset to go on from, or
// nullopt when the file arrived whole. Unavailable when it cannot be asked.
Result<std::optional<int64_t>> UploadOffset(client::CoordinatorApi& api,
                                            const client::routes::ArtifactPut& put,
                                            const FileDigest& d) {
  KICKOFF_ASSIGN_OR_RETURN(msg::UploadState up,
                           api.UploadState(put.task, put.name, put.attempt_id));
  if (up.complete && up.sha256 == d.sha256) {
    return std::optional<int64_t>();
  }
  return std::optional<int64_t>(std::clamp<int64_t>(up.received, 0, d.size));
}

// Closes a descriptor at the end of a scope.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) {
      ::close(fd);
    }
  }
};

Status Errno(const std::string& what) {
  return Status::IoError(what + ": " + std::strerror(errno));
}

// Copies in to out, hashing the bytes; fsyncs out.
Result<FileDigest> CopyHashed(int in, int out, const std::string& to) {
  Sha256 hash;
  std::vector<char> buf(1 << 20);
  int64_t size = 0;
  while (true) {
    const ssize_t n = ::read(in, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n < 0) {
      return Errno("reading the artifact");
    }
    if (n == 0) {
      break;
    }
    hash.Update(std::string_view(buf.data(), static_cast<size_t>(n)));
    size += n;
    for (ssize_t off = 0; off < n;) {
      const ssize_t w = ::write(out, buf.data() + off, static_cast<size_t>(n - off));
      if (w < 0 && errno == EINTR) {
        continue;
      }
      if (w < 0) {
        return Errno(to);
      }
      off += w;
    }
  }
  if (::fsync(out) != 0) {
    return Errno(to);
  }
  return FileDigest{hash.HexDigest(), size};
}

}  // namespace

Result<msg::SharedArtifact> PlaceArtifact(const WorkerOptions& options, const RunningTask& task,
                                          const std::string& name, const std::string& path) {
  namespace fs = std::filesystem;
  const std::string rel = artifact_root::PathOf(task.batch, task.id, task.attempt_id, name);
  const std::string dir =
      options.artifact_root + "/" + artifact_root::AttemptDir(task.batch, task.id, task.attempt_id);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    // kickoffd removes a task's directory once it is empty: it may have done
    // so between the steps of this one. Once more.
    ec.clear();
    fs::create_directories(dir, ec);
  }
  if (ec) {
    return Status::IoError(dir + ": " + ec.message());
  }
  const std::string final_path = options.artifact_root + "/" + rel;
  const std::string part = final_path + ".part";
  Fd in{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (in.fd < 0) {
    return Errno(path);
  }
  Fd out{::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
  if (out.fd < 0) {
    return Errno(part);
  }
  KICKOFF_ASSIGN_OR_RETURN(FileDigest d, CopyHashed(in.fd, out.fd, part));
  if (::close(out.fd) != 0) {
    out.fd = -1;
    return Errno(part);
  }
  out.fd = -1;
  if (::rename(part.c_str(), final_path.c_str()) != 0) {
    return Errno(final_path);
  }
  KICKOFF_RETURN_IF_ERROR(SyncDir(dir));
  KICKOFF_RETURN_IF_ERROR(SyncDir(fs::path(dir).parent_path().string()));  // t<task>/ got it
  return msg::SharedArtifact{name, rel, d.size, d.sha256};
}

Status DeliverArtifact(client::CoordinatorApi& api, const WorkerOptions& options,
                       const RunningTask& task, const std::string& name, const std::string& path,
                       msg::Completion& done, GrowingUpload* parts) {
  KICKOFF_FAILPOINT("worker.deliver.before_artifact");
  if (options.artifact_root.empty()) {
    KICKOFF_RETURN_IF_ERROR(UploadArtifact(api, options, task, name, path, parts));
    KICKOFF_FAILPOINT("worker.deliver.uploaded");
    done.artifacts.push_back(name);
    return Status::Ok();
  }
  Result<msg::SharedArtifact> placed = PlaceArtifact(options, task, name, path);
  if (!placed.ok()) {
    return placed.status().WithPrefix("writing " + name + " into the artifact root");
  }
  KICKOFF_FAILPOINT("worker.deliver.placed");
  done.shared_artifacts.push_back(*std::move(placed));
  return Status::Ok();
}

Result<std::string> FetchArtifact(client::CoordinatorApi& api, const WorkerOptions& options,
                                  int64_t task, const std::string& name,
                                  const std::string& download_to) {
  if (!options.artifact_root.empty()) {
    KICKOFF_ASSIGN_OR_RETURN(msg::ArtifactInfo info, api.ArtifactInfo(task, name));
    if (info.location == "shared") {
      // kickoffd's answer is read like any input: only a path of the layout.
      if (!artifact_root::Parse(info.path)) {
        return Status::InvalidArgument("artifact " + name + " of task " + std::to_string(task) +
                                       ": \"" + info.path +
                                       "\" is not a path of the artifact "
                                       "root's layout");
      }
      const std::string path = options.artifact_root + "/" + info.path;
      KICKOFF_ASSIGN_OR_RETURN(FileDigest d, Sha256File(path));
      if (d.size != info.size || d.sha256 != info.sha256) {
        return Status::Corruption(path + " has " + std::to_string(d.size) + " bytes with sha256 " +
                                  d.sha256 + ", kickoffd recorded " + std::to_string(info.size) +
                                  " bytes with " + info.sha256);
      }
      return path;
    }
  }
  KICKOFF_RETURN_IF_ERROR(api.Download(task, name, download_to));
  return download_to;
}

Status CheckArtifactRoot(client::CoordinatorApi& api, const std::string& root,
                         std::chrono::milliseconds wait, SteadyClock& clock) {
  KICKOFF_ASSIGN_OR_RETURN(std::string mine, artifact_root::ReadId(root));
  const auto until = clock.Now() + wait;
  Result<msg::Health> health = api.Health();
  while (!health.ok() && health.status().code() == StatusCode::kUnavailable &&
         clock.Now() < until) {
    clock.SleepFor(500ms);
    health = api.Health();
  }
  if (!health.ok()) {
    return health.status().WithPrefix("asking kickoffd for its artifact root");
  }
  if (health->artifact_root.empty()) {
    return Status::FailedPrecondition("kickoffd runs without --artifact-root; start it with " +
                                      root + " too, or the worker without it");
  }
  if (health->artifact_root != mine) {
    return Status::FailedPrecondition(root + "/" + std::string(artifact_root::kIdFile) + " is " +
                                      mine + ", kickoffd's artifact root is " +
                                      health->artifact_root + ": they are not the same directory");
  }
  return Status::Ok();
}

Status UploadArtifact(client::CoordinatorApi& api, const WorkerOptions& options,
                      const RunningTask& task, const std::string& name, const std::string& path,
                      GrowingUpload* parts) {
  std::optional<FileDigest> streamed = parts != nullptr ? parts->Finish() : std::nullopt;
  if (parts != nullptr && !streamed && !parts->why().empty()) {
    spdlog::info("worker {}: task {}: {} is sent whole: {}", options.name, task.id, name,
                 parts->why());
  }
  FileDigest d;
  if (streamed) {
    d = *streamed;
  } else {
    KICKOFF_ASSIGN_OR_RETURN(d, Sha256File(path));
  }
  client::routes::ArtifactPut put{task.id, name, task.attempt_id, d.size, d.sha256};
  Retry retry(task.cancel, options);
  bool resume = true;  // false once kickoffd refused to resume
  Status last;
  for (int attempt = 0;; ++attempt) {
    int64_t offset = attempt == 0 && streamed ? parts->sent() : 0;
    if (attempt > 0 && resume) {
      Result<std::optional<int64_t>> at = UploadOffset(api, put, d);
      if (!at.ok()) {
        last = at.status();
        if (last.code() == StatusCode::kUnavailable && retry.Wait()) {
          continue;
        }
        break;
      }
      if (!*at) {
        spdlog::info("worker {}: task {}: {} had arrived whole before the connection was lost",
                     options.name, task.id, name);
        return Status::Ok();
      }
      offset = **at;
      if (offset > 0) {
        spdlog::info("worker {}: task {}: resuming the upload of {} at byte {} of {}", options.name,
                     task.id, name, offset, d.size);
      }
    }
    put.offset = offset;
    last = api.Upload(put, path);
    if (last.ok()) {
      return Status::Ok();
    }
    if (offset > 0 && last.code() == StatusCode::kFailedPrecondition) {
      resume = false;  // the part is gone (or the attempt is): from the start, once
      continue;
    }
    if (last.code() != StatusCode::kUnavailable || !retry.Wait()) {
      break;
    }
  }
  return last.WithPrefix("upload of " + name);
}

void SendCompletion(client::CoordinatorApi& api, const WorkerOptions& options, RunningTask& task,
                    const msg::Completion& done) {
  task.completing = true;
  KICKOFF_FAILPOINT_HIT("worker.deliver.before_complete");
  Retry retry(task.cancel, options);
  for (int tries = 1;; ++tries) {
    const Status c = api.Complete(task.id, done);
    if (c.ok()) {
      KICKOFF_FAILPOINT_HIT("worker.deliver.completed");
    }
    if (c.ok() || c.code() != StatusCode::kUnavailable) {
      if (!c.ok()) {
        spdlog::warn("worker {}: completion of task {} refused: {}", options.name, task.id,
                     c.message());
      }
      // Refused at the first try, it was never stored: what the attempt
      // wrote into the shared root goes. (After a try that got no answer,
      // a refusal can be kickoffd answering after it stored the completion.)
      if (!c.ok() && tries == 1 && !done.shared_artifacts.empty()) {
        std::error_code ec;
        std::filesystem::remove_all(
            options.artifact_root + "/" +
                artifact_root::AttemptDir(task.batch, task.id, task.attempt_id),
            ec);
      }
      return;
    }
    if (!retry.Wait()) {
      spdlog::warn("worker {}: completion of task {} not delivered: {}", options.name, task.id,
                   c.message());
      return;
    }
  }
}

void SendFailure(client::CoordinatorApi& api, const WorkerOptions& options, RunningTask& task,
                 const std::string& what, const std::string& why) {
  spdlog::warn("worker {}: {} task {}: {}", options.name, what, task.id, why);
  SendCompletion(api, options, task, {task.attempt_id, false, why, {}, std::nullopt, {}});
}

void GiveBackOnStop(client::CoordinatorApi& api, const WorkerOptions& options, RunningTask& task) {
  if (!task.released_on_stop) {
    return;
  }
  const Status r = api.Release(task.id, task.attempt_id);
  spdlog::info("worker {}: task {}: lease given back{}", options.name, task.id,
               r.ok() ? "" : " (refused: " + r.message() + "; it expires)");
}

}  // namespace kickoff::worker
