#include "worker/worker_loop.h"

#include <filesystem>
#include <fstream>

#include <spdlog/spdlog.h>

#include "core/sha256.h"
#include "core/strict_json.h"

namespace kickoff::worker {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

std::string Tail(const std::string& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return s.size() > n ? s.substr(s.size() - n) : s;
}

bool IsFailure(MatchOutcome o) { return o != MatchOutcome::kCompleted && o != MatchOutcome::kInvalid; }

}  // namespace

Result<MatchJob> MatchJobFromPayload(const json& payload, const std::string& run_dir) {
  if (!payload.is_object()) {
    return Status::InvalidArgument("task payload is not an object");
  }
  MatchJob job;
  KICKOFF_ASSIGN_OR_RETURN(job.match, MatchSpec::FromJson(payload.value("match", json())));
  for (auto [key, out] : {std::pair{"left", &job.left}, std::pair{"right", &job.right}}) {
    KICKOFF_ASSIGN_OR_RETURN(TeamRegistry reg, TeamRegistry::Parse(json{{"teams", {payload.value(key, json())}}},
                                                                   std::string("payload ") + key, "/"));
    *out = reg.teams().at(0);
  }
  KICKOFF_ASSIGN_OR_RETURN(job.server, ParseServerSpec(payload.value("server", json()), "payload server"));
  Diagnostics diag("payload");
  ReadServerOptions(payload.value("batch_options", json::object()), "/batch_options", diag, &job.batch_options);
  const json limits = payload.value("limits", json::object());
  job.limits.attempts = limits.value("attempts", int64_t{3});
  job.limits.match_seconds = limits.value("match_seconds", int64_t{0});
  job.limits.stall_seconds = limits.value("stall_seconds", int64_t{60});
  KICKOFF_RETURN_IF_ERROR(diag.ToStatus());
  job.run_dir = run_dir;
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
    auto r = api.Call("POST", "/v1/lease",
                      json{{"worker", options_.name}, {"kinds", {"match"}}, {"slots", free}});
    if (!r.ok()) {
      spdlog::warn("worker {}: lease: {}", options_.name, r.status().message());
      if (r.status().code() == StatusCode::kPermissionDenied) {
        stops_ = 2;
        continue;
      }
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::milliseconds(5000));
      continue;
    }
    backoff = options_.poll;
    lease_ms_ = r->value("lease_ms", int64_t{60000});
    const json& tasks = (*r)["tasks"];
    for (const json& t : tasks) {
      auto a = std::make_unique<Active>();
      a->id = t["id"].get<int64_t>();
      a->attempt_id = t["attempt_id"].get<std::string>();
      Active* raw = a.get();
      std::lock_guard<std::mutex> lock(mu_);
      active_[a->id] = std::move(a);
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

void Worker::Heartbeats() {
  client::ApiClient api(endpoint_);
  auto next = std::chrono::steady_clock::now();
  while (stops_ < 3) {
    std::this_thread::sleep_for(50ms);
    if (std::chrono::steady_clock::now() < next) {
      continue;
    }
    next = std::chrono::steady_clock::now() + std::chrono::milliseconds(std::max<int64_t>(200, lease_ms_ / 4));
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
        spdlog::info("worker {}: task {} is no longer ours ({}), stopping it", options_.name, a->id,
                     r.status().message());
        a->cancel = true;
      }
    }
  }
}

void Worker::RunTask(Active* task, json lease) {
  const int64_t leased_at = std::chrono::duration_cast<std::chrono::milliseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count();
  client::ApiClient api(endpoint_);
  const std::string run_dir = options_.work_dir + "/" + options_.name + "/task-" + std::to_string(task->id) +
                              "-a" + std::to_string(lease.value("attempt", 0));
  const std::string tid = std::to_string(task->id);
  auto job = MatchJobFromPayload(lease["payload"], run_dir);
  json body = {{"attempt_id", task->attempt_id}};
  if (!job.ok()) {
    body["success"] = false;
    body["error"] = "bad task payload: " + job.status().message();
    (void)api.Call("POST", "/v1/tasks/" + tid + "/complete", body);
    task->done = true;
    return;
  }
  MatchRunner runner(launcher_, ports_, reaper_, options_.runner);
  MatchReport rep = runner.Run(*job, task->cancel);
  std::error_code ec;
  if (rep.outcome == MatchOutcome::kCancelled) {
    if (task->released_on_stop) {
      (void)api.Call("POST", "/v1/tasks/" + tid + "/release", json{{"attempt_id", task->attempt_id}});
    }
    fs::remove_all(run_dir, ec);
    task->done = true;
    return;
  }
  rep.timings["leased_at_ms"] = leased_at;
  json result = {{"outcome", std::string(Name(rep.outcome))},
                 {"validity", rep.validity},
                 {"timings", rep.timings},
                 {"provenance", rep.provenance},
                 {"exit_status", rep.exit_status}};
  if (rep.have_score) {
    result["left_score"] = rep.left_score;
    result["right_score"] = rep.right_score;
  }
  if (rep.left_penalty) {
    result["left_penalty"] = *rep.left_penalty;
    result["right_penalty"] = *rep.right_penalty;
  }
  if (!rep.detail.empty()) {
    result["provenance"]["detail"] = rep.detail;
  }
  const bool failed = IsFailure(rep.outcome);
  if (failed) {
    for (const char* who : {"server", "left", "right"}) {
      result["provenance"]["stderr_tail"][who] = Tail(run_dir + "/" + who + ".stderr", 2048);
    }
  }
  json names = json::array();
  bool uploads_ok = true;
  if (!failed) {
    for (const MatchArtifact& a : rep.artifacts) {
      auto d = Sha256File(a.path);
      if (!d.ok()) {
        continue;
      }
      std::string target = "/v1/tasks/" + tid + "/artifacts/" + a.name +
                           "?attempt_id=" + client::UrlEncode(task->attempt_id) +
                           "&size=" + std::to_string(d->size) + "&sha256=" + d->sha256;
      Status last;
      for (int attempt = 0; attempt < 4; ++attempt) {
        auto u = api.Upload(target, a.path);
        last = u.ok() ? Status::Ok() : u.status();
        if (u.ok() || u.status().code() != StatusCode::kUnavailable) {
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(200 << attempt));
      }
      if (!last.ok()) {
        spdlog::warn("worker {}: upload of {} for task {}: {}", options_.name, a.name, tid, last.message());
        uploads_ok = false;
        break;
      }
      names.push_back(a.name);
    }
  }
  body["success"] = !failed && uploads_ok;
  if (failed) {
    body["error"] = std::string(Name(rep.outcome)) + ": " + rep.detail;
  } else if (!uploads_ok) {
    body["error"] = "artifact upload failed";
  }
  body["result"] = result;
  body["artifacts"] = uploads_ok ? names : json::array();
  for (int attempt = 0; attempt < 5; ++attempt) {
    auto c = api.Call("POST", "/v1/tasks/" + tid + "/complete", body);
    if (c.ok() || c.status().code() != StatusCode::kUnavailable) {
      if (!c.ok()) {
        spdlog::warn("worker {}: completion of task {} refused: {}", options_.name, tid, c.status().message());
      }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300 << attempt));
  }
  fs::remove_all(run_dir, ec);
  task->done = true;
}

}  // namespace kickoff::worker
