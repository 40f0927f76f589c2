#include "worker/delivery.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "client/routes.h"
#include "core/sha256.h"

namespace kickoff::worker {
namespace {

using namespace std::chrono_literals;

// Retries of a delivery while the coordinator cannot be reached: backoff
// from 200 ms doubling up to 5 s, until the task is cancelled (its lease is
// gone, or the worker is told to give its leases back) or `retry_for` passes.
class Retry {
 public:
  Retry(const std::atomic<bool>& cancel, std::chrono::seconds retry_for)
      : cancel_(cancel), deadline_(std::chrono::steady_clock::now() + retry_for) {}
  // Waits before the next try; false when there is none.
  bool Wait() {
    const auto until = std::chrono::steady_clock::now() + backoff_;
    while (std::chrono::steady_clock::now() < until) {
      if (cancel_ || std::chrono::steady_clock::now() >= deadline_) {
        return false;
      }
      std::this_thread::sleep_for(std::min<std::chrono::milliseconds>(backoff_, 50ms));
    }
    backoff_ = std::min<std::chrono::milliseconds>(backoff_ * 2, 5s);
    return !cancel_;
  }

 private:
  const std::atomic<bool>& cancel_;
  std::chrono::steady_clock::time_point deadline_;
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

}  // namespace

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
  Retry retry(task.cancel, options.retry_for);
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
  Retry retry(task.cancel, options.retry_for);
  while (true) {
    const Status c = api.Complete(task.id, done);
    if (c.ok() || c.code() != StatusCode::kUnavailable) {
      if (!c.ok()) {
        spdlog::warn("worker {}: completion of task {} refused: {}", options.name, task.id,
                     c.message());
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
  SendCompletion(api, options, task, {task.attempt_id, false, why, {}, std::nullopt});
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
