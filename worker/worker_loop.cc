#include "worker/worker_loop.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "client/routes.h"
#include "core/failpoint.h"
#include "core/names.h"
#include "core/utf8.h"
#include "worker/delivery.h"
#include "worker/host.h"

namespace kickoff::worker {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

Worker::Worker(client::ApiFactory connect, WorkerOptions options, ProcessLauncher& launcher,
               PortAllocator& ports, GroupReaper* reaper)
    : connect_(std::move(connect)),
      options_(std::move(options)),
      env_{connect_, options_, launcher, ports, reaper} {
  // Servers and teams run in their own directories: every path they get is absolute.
  options_.work_dir = fs::absolute(options_.work_dir).lexically_normal().string();
}

Worker::~Worker() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& [id, a] : active_) {
    a->cancel = true;
    if (a->thread.joinable()) {
      a->thread.join();
    }
  }
}

StopLevel Worker::RaiseStop(StopLevel level) {
  StopLevel now = stop_.load();
  while (now < level && !stop_.compare_exchange_weak(now, level)) {
  }
  return std::max(now, level);
}

void Worker::Stop() {
  StopLevel now = stop_.load();
  if (RaiseStop(now == StopLevel::kRunning ? StopLevel::kDraining : StopLevel::kGivingBack) >=
      StopLevel::kGivingBack) {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [id, a] : active_) {
      a->released_on_stop = true;
      a->cancel = true;
    }
  }
}

void Worker::Reap() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto it = active_.begin(); it != active_.end();) {
    if (it->second->done) {
      it->second->thread.join();
      it = active_.erase(it);
    } else {
      ++it;
    }
  }
}

int Worker::Run() {
  const std::string base = options_.work_dir + "/" + options_.name;
  std::error_code ec;
  fs::remove_all(base, ec);  // run directories a previous run of this worker left behind
  fs::create_directories(base, ec);
  if (ec) {
    spdlog::error("worker: cannot create {}: {}", base, ec.message());
    return 1;
  }
  std::thread heartbeats([this] { Heartbeats(); });
  std::unique_ptr<client::CoordinatorApi> api = connect_();
  auto backoff = options_.poll;
  while (true) {
    Reap();
    size_t running;
    {
      std::lock_guard<std::mutex> lock(mu_);
      running = active_.size();
    }
    if (stop_ != StopLevel::kRunning) {
      if (running == 0) {
        break;
      }
      options_.clock->SleepFor(50ms);
      continue;
    }
    const int free = options_.slots - static_cast<int>(running);
    if (free <= 0) {
      options_.clock->SleepFor(50ms);
    } else if (!EnoughDisk(base)) {
      options_.clock->SleepFor(options_.poll);
    } else {
      switch (LeaseAndStart(*api, free)) {
        case Leased::kSome:
          backoff = options_.poll;
          break;
        case Leased::kNone:
          backoff = options_.poll;
          options_.clock->SleepFor(options_.poll);
          break;
        case Leased::kFailed:
          options_.clock->SleepFor(backoff);
          backoff = std::min(backoff * 2, std::chrono::milliseconds(5000));
          break;
        case Leased::kRefused:
          break;
      }
    }
  }
  RaiseStop(StopLevel::kStopped);  // ends the heartbeat thread
  heartbeats.join();
  fs::remove_all(base, ec);
  return 0;
}

Worker::Leased Worker::LeaseAndStart(client::CoordinatorApi& api, int free) {
  msg::LeaseRequest ask{options_.name, {}, free};
  for (const std::string& k : options_.kinds) {
    if (auto kind = ParseTaskKind(k); kind) {
      ask.kinds.push_back(*kind);
    }
  }
  Result<msg::LeaseReply> reply = api.Lease(ask);
  if (!reply.ok()) {
    spdlog::warn("worker {}: lease: {}", options_.name, reply.status().message());
    if (reply.status().code() == StatusCode::kPermissionDenied) {
      RaiseStop(StopLevel::kGivingBack);  // a worker without the token stops
      return Leased::kRefused;
    }
    return Leased::kFailed;
  }
  lease_ms_ = reply->lease_ms;
  ReportRefused(api, reply->refused);
  for (const msg::LeasedTask& t : reply->tasks) {
    Start(t);
  }
  return reply->tasks.empty() ? Leased::kNone : Leased::kSome;
}

void Worker::ReportRefused(client::CoordinatorApi& api,
                           const std::vector<msg::RefusedTask>& refused) {
  for (const msg::RefusedTask& bad : refused) {
    // A task this worker cannot read: reported failed with why, when the
    // reply said which task and attempt it was; otherwise its lease expires.
    spdlog::error("worker {}: task {}: {}", options_.name,
                  bad.id ? std::to_string(*bad.id) : std::string("(no id)"), bad.reason);
    bool running;
    {
      std::lock_guard<std::mutex> lock(mu_);
      running = active_.count(bad.attempt_id) != 0;
    }
    if (bad.reportable && !running) {
      RunningTask unread;
      unread.id = *bad.id;
      unread.attempt_id = bad.attempt_id;
      SendCompletion(api, options_, unread,
                     {bad.attempt_id,
                      false,
                      "the worker cannot read this task: " + bad.reason,
                      {},
                      std::nullopt,
                      {}});
    }
  }
}

void Worker::Start(const msg::LeasedTask& t) {
  std::lock_guard<std::mutex> lock(mu_);
  if (active_.count(t.attempt_id) != 0) {
    spdlog::error("worker {}: lease reply: task {} under attempt {}, which runs already",
                  options_.name, t.id, t.attempt_id);
    return;
  }
  auto a = std::make_unique<RunningTask>();
  a->id = t.id;
  a->batch = t.batch;
  a->attempt_id = t.attempt_id;
  a->run_dir = options_.work_dir + "/" + options_.name + "/task-" + std::to_string(t.id) + "-a" +
               std::to_string(t.attempt);
  std::set<int> taken;
  for (const auto& [id, other] : active_) {
    taken.insert(other->slot);
  }
  while (taken.count(a->slot) != 0) {
    ++a->slot;
  }
  RunningTask* raw = a.get();
  active_[a->attempt_id] = std::move(a);
  raw->thread = std::thread([this, raw, t] { RunTask(raw, t); });
}

bool Worker::EnoughDisk(const std::string& dir) {
  if (options_.min_free_bytes <= 0) {
    return true;
  }
  const int64_t free = FreeBytes(dir);
  const bool enough = free < 0 || free >= options_.min_free_bytes;  // unknown: do not stop on it
  const auto now = options_.clock->Now();
  if (!enough && (!low_disk_ || now - last_disk_warning_ >= std::chrono::seconds(60))) {
    spdlog::warn(
        "worker {}: only {} MB free in {}, less than the {} MB a match needs (--min-free-mb): "
        "leasing nothing until there is more",
        options_.name, free >> 20, dir, options_.min_free_bytes >> 20);
    last_disk_warning_ = now;
  }
  if (enough && low_disk_) {
    spdlog::info("worker {}: {} MB free in {} again, leasing", options_.name, free >> 20, dir);
  }
  low_disk_ = !enough;
  return enough;
}

void Worker::Heartbeats() {
  std::unique_ptr<client::CoordinatorApi> api = connect_();
  auto next = options_.clock->Now();
  while (stop_ < StopLevel::kStopped) {
    options_.clock->SleepFor(50ms);
    if (options_.clock->Now() < next) {
      continue;
    }
    next = options_.clock->Now() + std::chrono::milliseconds(std::max<int64_t>(200, lease_ms_ / 4));
    if (!BeatOnce(*api)) {
      // Not reachable now: the other tasks' beats would each wait out the
      // timeout too. All of them again in a second.
      next = std::min(next, options_.clock->Now() + 1s);
    }
  }
}

bool Worker::BeatOnce(client::CoordinatorApi& api) {
  std::vector<std::pair<RunningTask*, std::string>> beats;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& [id, a] : active_) {
      if (!a->done) {
        beats.emplace_back(a.get(), a->attempt_id);
      }
    }
  }
  if (beats.empty()) {
    return true;
  }
  std::vector<std::pair<RunningTask*, std::string>> singles;
  if (batched_heartbeats_) {
    std::optional<bool> reached = BeatAll(api, beats, &singles);
    if (reached) {
      if (!*reached) {
        return false;
      }
      beats = std::move(singles);
    }
  }
  for (auto& [a, attempt] : beats) {
    Result<msg::HeartbeatReply> r = api.Heartbeat(a->id, attempt);
    const StatusCode code = r.ok() ? StatusCode::kOk : r.status().code();
    Refused(*a, code, r.ok() ? "" : r.status().message());
    if (code == StatusCode::kUnavailable) {
      return false;
    }
  }
  return true;
}

std::optional<bool> Worker::BeatAll(client::CoordinatorApi& api,
                                    const std::vector<std::pair<RunningTask*, std::string>>& beats,
                                    std::vector<std::pair<RunningTask*, std::string>>* singles) {
  // Each task once: a second attempt of a task (an old one winding down
  // beside a new lease of it) gets a heartbeat of its own.
  msg::WorkerHeartbeat beat{options_.name, {}};
  std::map<int64_t, RunningTask*> by_task;
  for (const auto& [a, attempt] : beats) {
    if (by_task.emplace(a->id, a).second && beat.leases.size() < msg::WorkerHeartbeat::kMaxLeases) {
      beat.leases.push_back({a->id, attempt});
    } else {
      singles->emplace_back(a, attempt);
    }
  }
  Result<msg::WorkerHeartbeatReply> r = api.HeartbeatAll(beat);
  if (!r.ok() && r.status().code() == StatusCode::kNotFound) {
    spdlog::info(
        "worker {}: the coordinator has no POST /v1/heartbeat (older than this worker): "
        "a heartbeat per task from now on",
        options_.name);
    batched_heartbeats_ = false;
    singles->clear();
    return std::nullopt;
  }
  if (!r.ok()) {
    if (r.status().code() != StatusCode::kUnavailable) {
      spdlog::warn("worker {}: heartbeat refused: {}", options_.name, r.status().message());
    }
    return r.status().code() != StatusCode::kUnavailable;
  }
  for (const msg::LeaseRefusal& no : r->refused) {
    if (auto it = by_task.find(no.task); it != by_task.end()) {
      Refused(*it->second, no.code(), no.detail);
    }
  }
  return true;
}

void Worker::Refused(RunningTask& a, StatusCode code, const std::string& why) {
  if (code != StatusCode::kCancelled && code != StatusCode::kFailedPrecondition) {
    return;
  }
  if (a.completing) {
    // Most likely its completion was stored in the meantime; if it was
    // refused instead, the completion says so.
    spdlog::debug("worker {}: task {}: heartbeat refused while completing ({})", options_.name,
                  a.id, why);
  } else {
    spdlog::info("worker {}: task {} is no longer ours ({}), stopping it", options_.name, a.id,
                 why);
  }
  a.cancel = true;
}

void Worker::RunTask(RunningTask* task, const msg::LeasedTask& lease) {
  try {
    switch (lease.kind) {
      case TaskKind::kExtract:
        RunExtractTask(env_, *task, lease.payload);
        break;
      case TaskKind::kTrain:
        RunTrainTask(env_, *task, lease.payload);
        break;
      case TaskKind::kMatch:
        RunMatchTask(env_, *task, lease.payload);
        break;
    }
  } catch (const std::exception& e) {
    // A fault this worker did not foresee: the task fails with it, and the
    // worker goes on with the next one.
    const std::string why = std::string("the worker failed on this task: ") + ValidUtf8(e.what());
    spdlog::error("worker {}: task {}: {}", options_.name, task->id, why);
    if (!task->completing) {
      std::unique_ptr<client::CoordinatorApi> api = connect_();
      SendCompletion(*api, options_, *task, {task->attempt_id, false, why, {}, std::nullopt, {}});
    }
  }
  KICKOFF_FAILPOINT_HIT("worker.task.before_cleanup");
  std::error_code ec;
  fs::remove_all(task->run_dir, ec);
  task->done = true;
}

}  // namespace kickoff::worker
