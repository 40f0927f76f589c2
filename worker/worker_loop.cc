#include "worker/worker_loop.h"

#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <tuple>

#include "analysis/dataset_writer.h"
#include "core/batch_spec.h"
#include "core/clock.h"
#include "core/messages.h"
#include "core/names.h"
#include "core/sha256.h"
#include "core/strict_json.h"
#include "core/utf8.h"
#include "trainer/train_job.h"

namespace kickoff::worker {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

// The last at most n bytes of a process's output, as valid UTF-8 (whatever
// the team's locale wrote) cut on a character boundary, read from the end of
// the file however large it is.
std::string Tail(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    return "";
  }
  const std::streamoff size = in.tellg();
  const std::streamoff want = static_cast<std::streamoff>(n) + 3;  // the bytes of a character cut at the front
  const std::streamoff start = size > want ? size - want : 0;
  in.seekg(start);
  std::string s(static_cast<size_t>(size - start), '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  return Utf8Tail(s, n);
}

bool IsFailure(MatchOutcome o) {
  return o != MatchOutcome::kCompleted && o != MatchOutcome::kInvalid;
}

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

std::string ArtifactTarget(const std::string& tid, const std::string& name,
                           const std::string& attempt_id) {
  return "/v1/tasks/" + tid + "/artifacts/" + name + "?attempt_id=" + client::UrlEncode(attempt_id);
}

// PUT one artifact of an attempt. While the coordinator cannot be reached it
// tries again; before each new try it asks how much of the file arrived and
// sends only the rest (nothing at all when it was stored whole). When it was
// sent in parts while it was written (`parts`, not stopped), only the rest
// is sent and hashed.
Status UploadArtifact(client::ApiClient& api, const std::string& worker, const std::string& tid,
                      const std::string& attempt_id, const std::string& name,
                      const std::string& path, const std::atomic<bool>& cancel,
                      std::chrono::seconds retry_for, GrowingUpload* parts = nullptr) {
  std::optional<FileDigest> streamed = parts != nullptr ? parts->Finish() : std::nullopt;
  if (parts != nullptr && !streamed && !parts->why().empty()) {
    spdlog::info("worker {}: task {}: {} is sent whole: {}", worker, tid, name, parts->why());
  }
  FileDigest d;
  if (streamed) {
    d = *streamed;
  } else {
    KICKOFF_ASSIGN_OR_RETURN(d, Sha256File(path));
  }
  const std::string target = ArtifactTarget(tid, name, attempt_id) +
                             "&size=" + std::to_string(d.size) + "&sha256=" + d.sha256;
  const std::string state =
      "/v1/tasks/" + tid + "/uploads/" + name + "?attempt_id=" + client::UrlEncode(attempt_id);
  Retry retry(cancel, retry_for);
  bool resume = true;  // false once kickoffd refused to resume
  Status last;
  for (int attempt = 0;; ++attempt) {
    int64_t offset = attempt == 0 && streamed ? parts->sent() : 0;
    if (attempt > 0 && resume) {
      auto st = api.Call("GET", state);
      if (!st.ok()) {
        last = st.status();
        if (last.code() != StatusCode::kUnavailable) {
          break;
        }
        if (!retry.Wait()) {
          break;
        }
        continue;
      }
      Result<msg::UploadState> up = msg::UploadState::FromJson(*st, "upload state");
      if (!up.ok()) {
        last = up.status();
        break;
      }
      if (up->complete && up->sha256 == d.sha256) {
        spdlog::info("worker {}: task {}: {} had arrived whole before the connection was lost",
                     worker, tid, name);
        return Status::Ok();
      }
      offset = std::clamp<int64_t>(up->received, 0, d.size);
      if (offset > 0) {
        spdlog::info("worker {}: task {}: resuming the upload of {} at byte {} of {}", worker, tid,
                     name, offset, d.size);
      }
    }
    auto u = api.Upload(offset > 0 ? target + "&offset=" + std::to_string(offset) : target, path,
                        static_cast<uint64_t>(offset));
    if (u.ok()) {
      return Status::Ok();
    }
    last = u.status();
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

// POST the completion; while the coordinator cannot be reached, again.
// `completing` is set first: from then on a refused heartbeat can be the
// coordinator answering after it stored this completion.
void SendCompletion(client::ApiClient& api, const std::string& worker, const std::string& tid,
                    const json& body, const std::atomic<bool>& cancel,
                    std::atomic<bool>& completing, std::chrono::seconds retry_for) {
  completing = true;
  Retry retry(cancel, retry_for);
  while (true) {
    auto c = api.Call("POST", "/v1/tasks/" + tid + "/complete", body);
    if (c.ok() || c.status().code() != StatusCode::kUnavailable) {
      if (!c.ok()) {
        spdlog::warn("worker {}: completion of task {} refused: {}", worker, tid,
                     c.status().message());
      }
      return;
    }
    if (!retry.Wait()) {
      spdlog::warn("worker {}: completion of task {} not delivered: {}", worker, tid,
                   c.status().message());
      return;
    }
  }
}

}  // namespace

std::vector<int> SlotCpus(const std::vector<int>& allowed, int slots, int slot) {
  const int n = static_cast<int>(allowed.size());
  if (slots <= 1 || n < slots || slot < 0 || slot >= slots) {
    return {};
  }
  return std::vector<int>(allowed.begin() + slot * n / slots,
                          allowed.begin() + (slot + 1) * n / slots);
}

std::string HostName() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) {
    return "";
  }
  return host;
}

int64_t FreeBytes(const std::string& dir) {
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) {
    return -1;
  }
  return static_cast<int64_t>(v.f_bavail) * static_cast<int64_t>(v.f_frsize);
}

std::vector<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> out;
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) {
        out.push_back(c);
      }
    }
  }
  return out;
}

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

trainer::TrainJob TrainJobOf(const msg::TrainPayload& payload) {
  trainer::TrainJob job;
  job.team = payload.team;
  job.level = payload.level;
  job.max_samples = payload.max_samples;
  job.config.hidden.assign(payload.hidden.begin(), payload.hidden.end());
  job.config.epochs = static_cast<int>(payload.epochs);
  job.config.seed = static_cast<uint64_t>(payload.seed);
  return job;
}

Worker::Worker(client::Endpoint coordinator, WorkerOptions options, ProcessLauncher& launcher,
               PortAllocator& ports, GroupReaper* reaper)
    : endpoint_(std::move(coordinator)),
      options_(std::move(options)),
      launcher_(launcher),
      ports_(ports),
      reaper_(reaper) {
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

void Worker::Stop() {
  if (++stops_ >= 2) {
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
  client::ApiClient api(endpoint_);
  auto backoff = options_.poll;
  while (true) {
    Reap();
    size_t running;
    {
      std::lock_guard<std::mutex> lock(mu_);
      running = active_.size();
    }
    if (stops_ > 0) {
      if (running == 0) {
        break;
      }
      std::this_thread::sleep_for(50ms);
      continue;
    }
    const int free = options_.slots - static_cast<int>(running);
    if (free <= 0) {
      std::this_thread::sleep_for(50ms);
      continue;
    }
    if (!EnoughDisk(base)) {
      std::this_thread::sleep_for(options_.poll);
      continue;
    }
    msg::LeaseRequest ask{options_.name, {}, free};
    for (const std::string& k : options_.kinds) {
      if (auto kind = ParseTaskKind(k); kind) {
        ask.kinds.push_back(*kind);
      }
    }
    auto r = api.Call("POST", "/v1/lease", ask.ToJson());
    Result<msg::LeaseReply> reply =
        r.ok() ? msg::LeaseReply::FromJson(*r, "lease reply") : Result<msg::LeaseReply>(r.status());
    if (!reply.ok()) {
      spdlog::warn("worker {}: lease: {}", options_.name, reply.status().message());
      if (reply.status().code() == StatusCode::kPermissionDenied) {
        stops_ = 2;
        continue;
      }
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::milliseconds(5000));
      continue;
    }
    backoff = options_.poll;
    lease_ms_ = reply->lease_ms;
    for (const msg::RefusedTask& bad : reply->refused) {
      // A task this worker cannot read: reported failed with why, when the
      // reply said which task and attempt it was; otherwise its lease expires.
      spdlog::error("worker {}: task {}: {}", options_.name,
                    bad.id ? std::to_string(*bad.id) : std::string("(no id)"), bad.reason);
      if (bad.reportable && active_.count(bad.attempt_id) == 0) {
        std::atomic<bool> never{false}, completing{false};
        SendCompletion(api, options_.name, std::to_string(*bad.id),
                       msg::Completion{bad.attempt_id, false, "the worker cannot read this task: " +
                                                                  bad.reason, {}, std::nullopt}
                           .ToJson(),
                       never, completing, options_.retry_for);
      }
    }
    const std::vector<msg::LeasedTask>& tasks = reply->tasks;
    for (const msg::LeasedTask& t : tasks) {
      std::lock_guard<std::mutex> lock(mu_);
      if (active_.count(t.attempt_id) != 0) {
        spdlog::error("worker {}: lease reply: task {} under attempt {}, which runs already",
                      options_.name, t.id, t.attempt_id);
        continue;
      }
      auto a = std::make_unique<Active>();
      a->id = t.id;
      a->attempt_id = t.attempt_id;
      Active* raw = a.get();
      std::set<int> taken;
      for (const auto& [id, other] : active_) {
        taken.insert(other->slot);
      }
      while (taken.count(a->slot) != 0) {
        ++a->slot;
      }
      active_[a->attempt_id] = std::move(a);
      raw->thread = std::thread([this, raw, t] { RunTask(raw, t); });
    }
    if (tasks.empty()) {
      std::this_thread::sleep_for(options_.poll);
    }
  }
  stops_ = std::max(stops_.load(), 3);  // ends the heartbeat thread
  heartbeats.join();
  fs::remove_all(base, ec);
  return 0;
}

bool Worker::EnoughDisk(const std::string& dir) {
  if (options_.min_free_bytes <= 0) {
    return true;
  }
  const int64_t free = FreeBytes(dir);
  const bool enough = free < 0 || free >= options_.min_free_bytes;  // unknown: do not stop on it
  const auto now = std::chrono::steady_clock::now();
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
  client::ApiClient api(endpoint_);
  auto next = std::chrono::steady_clock::now();
  while (stops_ < 3) {
    std::this_thread::sleep_for(50ms);
    if (std::chrono::steady_clock::now() < next) {
      continue;
    }
    next = std::chrono::steady_clock::now() +
           std::chrono::milliseconds(std::max<int64_t>(200, lease_ms_ / 4));
    std::vector<std::pair<Active*, std::string>> beats;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& [id, a] : active_) {
        if (!a->done) {
          beats.emplace_back(a.get(), a->attempt_id);
        }
      }
    }
    for (auto& [a, attempt] : beats) {
      auto r = api.Call("POST", "/v1/tasks/" + std::to_string(a->id) + "/heartbeat",
                        json{{"attempt_id", attempt}});
      if (!r.ok() && (r.status().code() == StatusCode::kCancelled ||
                      r.status().code() == StatusCode::kFailedPrecondition)) {
        if (a->completing) {
          // Most likely its completion was stored in the meantime; if it was
          // refused instead, the completion says so.
          spdlog::debug("worker {}: task {}: heartbeat refused while completing ({})",
                        options_.name, a->id, r.status().message());
        } else {
          spdlog::info("worker {}: task {} is no longer ours ({}), stopping it", options_.name,
                       a->id, r.status().message());
        }
        a->cancel = true;
      }
      if (!r.ok() && r.status().code() == StatusCode::kUnavailable) {
        // Not reachable now: the other tasks' beats would each wait out the
        // timeout too. All of them again in a second.
        next = std::min(next, std::chrono::steady_clock::now() + std::chrono::seconds(1));
        break;
      }
    }
  }
}

void Worker::RunTask(Active* task, const msg::LeasedTask& lease) {
  const std::string run_dir = options_.work_dir + "/" + options_.name + "/task-" +
                              std::to_string(task->id) + "-a" + std::to_string(lease.attempt);
  try {
    switch (lease.kind) {
      case TaskKind::kExtract:
        RunExtract(task, lease.payload, run_dir);
        break;
      case TaskKind::kTrain:
        RunTrain(task, lease.payload, run_dir);
        break;
      case TaskKind::kMatch:
        RunMatch(task, lease.payload, run_dir);
        break;
    }
  } catch (const std::exception& e) {
    // A fault this worker did not foresee: the task fails with it, and the
    // worker goes on with the next one.
    const std::string why = std::string("the worker failed on this task: ") + ValidUtf8(e.what());
    spdlog::error("worker {}: task {}: {}", options_.name, task->id, why);
    if (!task->completing) {
      client::ApiClient api(endpoint_);
      SendCompletion(api, options_.name, std::to_string(task->id),
                     msg::Completion{task->attempt_id, false, why, {}, std::nullopt}.ToJson(),
                     task->cancel, task->completing, options_.retry_for);
    }
  }
  std::error_code ec;
  fs::remove_all(run_dir, ec);
  task->done = true;
}

void Worker::RunMatch(Active* task, const json& payload, const std::string& run_dir) {
  const int64_t leased_at = NowMs();
  client::ApiClient api(endpoint_);
  const std::string tid = std::to_string(task->id);
  Result<msg::MatchPayload> read = msg::MatchPayload::FromJson(payload, "payload");
  json body = {{"attempt_id", task->attempt_id}};
  if (!read.ok()) {
    body["success"] = false;
    body["error"] = "bad task payload: " + read.status().message();
    SendCompletion(api, options_.name, tid, body, task->cancel, task->completing,
                   options_.retry_for);
    return;
  }
  MatchJob job = MatchJobOf(*read, run_dir);
  // Models the teams play with: artifacts of the batch's train tasks.
  const std::map<std::string, msg::ModelRef>& models = read->models;
  if (!models.empty()) {
    std::error_code mec;
    fs::create_directories(run_dir + "/models", mec);
  }
  for (const auto& [team, ref] : models) {
    const std::string& artifact = ref.artifact;
    const int64_t from = ref.task;
    const std::string path = run_dir + "/models/" + team + "." + artifact;
    Status got = api.Download("/v1/tasks/" + std::to_string(from) + "/artifacts/" + artifact, path);
    if (!got.ok()) {
      body["success"] = false;
      body["error"] = "download of the model " + artifact + " of task " + std::to_string(from) +
                      ": " + got.message();
      SendCompletion(api, options_.name, tid, body, task->cancel, task->completing,
                     options_.retry_for);
      return;
    }
    (job.match.left == team ? job.left_model : job.right_model) = path;
  }
  if (options_.pin_cpus && job.server.pin_cpus) {
    job.cpus = SlotCpus(AllowedCpus(), options_.slots, task->slot);
  }
  MatchRunner runner(launcher_, ports_, reaper_, options_.runner);
  // The logs go in parts while the match runs, from a thread of their own
  // on its own connection.
  std::map<std::string, std::unique_ptr<GrowingUpload>> parts;
  for (const MatchArtifact& log : StreamedLogs(run_dir)) {
    parts[log.name] = std::make_unique<GrowingUpload>(
        log.path, ArtifactTarget(tid, log.name, task->attempt_id), options_.part_bytes);
  }
  std::mutex parts_mu;
  std::condition_variable parts_cv;
  bool match_over = false;
  std::thread sender;
  if (options_.part_bytes > 0) {
    sender = std::thread([&] {
      client::ApiClient own(endpoint_);
      std::unique_lock<std::mutex> lock(parts_mu);
      while (!parts_cv.wait_for(lock, options_.part_period, [&] { return match_over; })) {
        lock.unlock();
        for (auto& [name, part] : parts) {
          part->SendPart(own);
        }
        lock.lock();
      }
    });
  }
  // The sender stops once the match is over, however Run ends: a thread
  // still joinable at the end of its scope would end the worker.
  auto stop_sender = [&] {
    {
      std::lock_guard<std::mutex> lock(parts_mu);
      match_over = true;
    }
    parts_cv.notify_all();
    if (sender.joinable()) {
      sender.join();
    }
  };
  struct StopOnExit {
    decltype(stop_sender)& stop;
    ~StopOnExit() { stop(); }
  } stop_on_exit{stop_sender};
  MatchReport rep = runner.Run(job, task->cancel);
  stop_sender();

  auto give_back = [&] {
    if (task->released_on_stop) {
      auto r =
          api.Call("POST", "/v1/tasks/" + tid + "/release", json{{"attempt_id", task->attempt_id}});
      spdlog::info("worker {}: task {}: lease given back{}", options_.name, tid,
                   r.ok() ? "" : " (refused: " + r.status().message() + "; it expires)");
    }
  };
  // A match that failed while the worker was told to give its leases back
  // (under a batch scheduler, its processes got the same SIGTERM) is not
  // the match's failure: it runs again elsewhere.
  if (rep.outcome == MatchOutcome::kCancelled ||
      (task->released_on_stop && IsFailure(rep.outcome))) {
    give_back();
    return;
  }
  rep.timings["leased_at_ms"] = leased_at;
  rep.provenance["worker"] = options_.name;  // which worker, on which host, played it
  rep.provenance["host"] = HostName();
  msg::MatchResult result;
  result.outcome = rep.outcome;
  result.validity = rep.validity;
  result.timings = rep.timings;
  result.provenance = rep.provenance;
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
  const bool failed = IsFailure(rep.outcome);
  if (failed) {
    for (const char* who : {"server", "left", "right"}) {
      result.provenance["stderr_tail"][who] = Tail(run_dir + "/" + who + ".stderr", 2048);
    }
  }
  std::vector<std::string> names;
  Status uploads;
  const auto upload_start = std::chrono::steady_clock::now();
  if (!failed) {
    // Up to three uploads at once, each on its own connection.
    std::vector<Status> done(rep.artifacts.size());
    std::atomic<size_t> next{0};
    auto uploader = [&] {
      client::ApiClient own(endpoint_);
      for (size_t i; (i = next++) < rep.artifacts.size();) {
        // A log written again after the match is not the file the parts came from.
        auto part = rep.artifacts[i].streamed ? parts.find(rep.artifacts[i].name) : parts.end();
        done[i] = UploadArtifact(own, options_.name, tid, task->attempt_id, rep.artifacts[i].name,
                                 rep.artifacts[i].path, task->cancel, options_.retry_for,
                                 part == parts.end() ? nullptr : part->second.get());
      }
    };
    std::vector<std::thread> threads;
    for (size_t t = 0; t < std::min<size_t>(3, rep.artifacts.size()); ++t) {
      threads.emplace_back(uploader);
    }
    for (auto& t : threads) {
      t.join();
    }
    for (size_t i = 0; i < done.size() && uploads.ok(); ++i) {
      uploads = done[i];
      if (uploads.ok()) {
        names.push_back(rep.artifacts[i].name);
      } else {
        spdlog::warn("worker {}: task {}: {}", options_.name, tid, uploads.message());
      }
    }
  }
  if (task->cancel && !uploads.ok()) {
    give_back();  // the uploads stopped because the task was cancelled or given back
    return;
  }
  result.timings["uploads_ms"] = std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::steady_clock::now() - upload_start)
                                     .count();
  msg::Completion done{task->attempt_id, !failed && uploads.ok(), "", {}, result.ToJson()};
  if (failed) {
    done.error = std::string(Name(rep.outcome)) + ": " + ValidUtf8(rep.detail);
  } else if (!uploads.ok()) {
    done.error = "artifact upload failed: " + uploads.message();
  } else {
    done.artifacts = names;
  }
  SendCompletion(api, options_.name, tid, done.ToJson(), task->cancel, task->completing,
                 options_.retry_for);
}

void Worker::RunExtract(Active* task, const json& payload, const std::string& run_dir) {
  client::ApiClient api(endpoint_);
  const std::string tid = std::to_string(task->id);
  json body = {{"attempt_id", task->attempt_id}, {"success", false}};
  auto fail = [&](const std::string& why) {
    spdlog::warn("worker {}: extract task {}: {}", options_.name, tid, why);
    body["error"] = why;
    SendCompletion(api, options_.name, tid, body, task->cancel, task->completing,
                   options_.retry_for);
  };
  Result<msg::ExtractPayload> job = msg::ExtractPayload::FromJson(payload, "payload");
  if (!job.ok()) {
    return fail("bad task payload: " + job.status().message());
  }
  std::error_code ec;
  fs::create_directories(run_dir, ec);
  // The log keeps its id as its file name, so that the shards carry it.
  const std::string log = run_dir + "/" + job->log_id + ".rcg.gz";
  Status got = api.Download(
      "/v1/tasks/" + std::to_string(job->match_task) + "/artifacts/" + job->artifact, log);
  if (!got.ok()) {
    return fail("download of " + job->artifact + " of task " + std::to_string(job->match_task) +
                ": " + got.message());
  }
  if (task->cancel) {
    return;
  }
  analysis::ExtractOptions o;
  std::map<std::string, std::string> team_of;  // log name -> registry name
  for (const auto& t : job->teams) {
    o.teams.push_back(job->log_names[t]);
    team_of[job->log_names[t]] = t;
  }
  o.levels = job->levels;
  o.out_dir = run_dir + "/shards";
  o.gzip = true;
  Result<analysis::ExtractResult> r = analysis::ExtractLog(log, o);
  if (!r.ok()) {
    return fail("extraction: " + r.status().message());
  }
  json shards = json::array();
  json names = json::array();
  for (const analysis::ShardInfo& sh : r->shards) {
    const std::string name = fs::path(sh.path).filename().string();
    if (task->cancel) {
      return;
    }
    Status up = UploadArtifact(api, options_.name, tid, task->attempt_id, name, sh.path,
                               task->cancel, options_.retry_for);
    if (!up.ok()) {
      return fail("artifact upload failed: " + up.message());
    }
    names.push_back(name);
    shards.push_back({{"team", team_of[sh.team]},
                      {"level", std::string(Name(sh.level))},
                      {"artifact", name},
                      {"samples", sh.samples}});
  }
  const analysis::PassStats& st = r->stats;
  body["success"] = true;
  body["artifacts"] = names;
  body["result"] = {{"shards", shards},
                    {"log",
                     {{"id", r->log_id},
                      {"left", r->left},
                      {"right", r->right},
                      {"damaged_lines", r->damaged_lines},
                      {"first_damage", r->first_damage}}},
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
  SendCompletion(api, options_.name, tid, body, task->cancel, task->completing, options_.retry_for);
}

void Worker::RunTrain(Active* task, const json& payload, const std::string& run_dir) {
  client::ApiClient api(endpoint_);
  const std::string tid = std::to_string(task->id);
  json body = {{"attempt_id", task->attempt_id}, {"success", false}};
  auto fail = [&](const std::string& why) {
    spdlog::warn("worker {}: train task {}: {}", options_.name, tid, why);
    body["error"] = why;
    SendCompletion(api, options_.name, tid, body, task->cancel, task->completing,
                   options_.retry_for);
  };
  Result<msg::TrainPayload> parsed = msg::TrainPayload::FromJson(payload, "payload");
  if (!parsed.ok()) {
    return fail("bad task payload: " + parsed.status().message());
  }
  const int64_t batch = parsed->batch;
  trainer::TrainJob job = TrainJobOf(*parsed);
  const std::string team = job.team;
  const std::string level_name(Name(job.level));
  // The batch's shards of this team and level.
  auto listing = api.Call("GET", "/v1/datasets?batch=" + std::to_string(batch) +
                                     "&team=" + client::UrlEncode(team) + "&shards=1");
  if (!listing.ok()) {
    return fail("listing the shards: " + listing.status().message());
  }
  std::error_code ec;
  fs::create_directories(run_dir + "/shards", ec);
  Result<msg::DatasetList> listed = msg::DatasetList::FromJson(*listing, "datasets reply");
  if (!listed.ok() || !listed->shards) {
    return fail("listing the shards: " + (listed.ok() ? std::string("datasets reply: no \"shards\"")
                                                      : listed.status().message()));
  }
  for (const msg::ShardListed& sh : *listed->shards) {
    if (sh.level != job.level) {
      continue;
    }
    const std::string& name = sh.artifact;
    const std::string path = run_dir + "/shards/" + name;
    if (!IsSafeFileName(name)) {
      return fail("shard artifact name \"" + name + "\" is not a safe file name");
    }
    Status got = api.Download("/v1/tasks/" + std::to_string(sh.task) + "/artifacts/" + name, path);
    if (!got.ok()) {
      return fail("download of shard " + name + ": " + got.message());
    }
    job.shards.push_back(path);
    if (task->cancel) {
      return;
    }
  }
  if (job.shards.empty()) {
    return fail("batch " + std::to_string(batch) + " has no " + level_name + " shards of " + team);
  }
  const std::string model_name = team + "." + level_name + ".model";
  const std::string metrics_name = team + "." + level_name + ".metrics.json";
  job.model_path = run_dir + "/" + model_name;
  Result<json> metrics = trainer::TrainLevel(job);
  if (!metrics.ok()) {
    return fail("training: " + metrics.status().message());
  }
  std::ofstream(run_dir + "/" + metrics_name) << metrics->dump(2) << "\n";
  for (const std::string& name : {model_name, metrics_name}) {
    Status up = UploadArtifact(api, options_.name, tid, task->attempt_id, name,
                               run_dir + "/" + name, task->cancel, options_.retry_for);
    if (!up.ok()) {
      return fail("artifact upload failed: " + up.message());
    }
  }
  body["success"] = true;
  body["artifacts"] = {model_name, metrics_name};
  msg::TrainResult result;
  result.artifact = model_name;
  result.metrics = *metrics;
  Diagnostics mdiag("the trainer's metrics");
  ObjectReader mr(*metrics, "", mdiag);
  mr.Int("samples", &result.samples, true);
  mr.Number("top1", &result.top1, true);
  mr.Number("top2", &result.top2, true);
  if (!mdiag.empty()) {
    return fail("training: " + mdiag.ToStatus().message());
  }
  body["result"] = result.ToJson();
  SendCompletion(api, options_.name, tid, body, task->cancel, task->completing, options_.retry_for);
}

}  // namespace kickoff::worker
