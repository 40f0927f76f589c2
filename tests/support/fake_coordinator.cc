#include "tests/support/fake_coordinator.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/sha256.h"

namespace kickoff::testing {

class FakeCoordinator::Connection : public client::CoordinatorApi {
 public:
  explicit Connection(FakeCoordinator& fake) : f_(fake) {}

  Result<msg::LeaseReply> Lease(const msg::LeaseRequest& ask) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("lease"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    msg::LeaseReply reply;
    reply.lease_ms = f_.lease_ms_;
    reply.refused = std::exchange(f_.refused_, {});
    for (auto it = f_.queued_.begin();
         it != f_.queued_.end() && static_cast<int64_t>(reply.tasks.size()) < ask.slots;) {
      if (std::find(ask.kinds.begin(), ask.kinds.end(), it->kind) != ask.kinds.end()) {
        reply.tasks.push_back(*it);
        it = f_.queued_.erase(it);
      } else {
        ++it;
      }
    }
    return reply;
  }
  Result<msg::HeartbeatReply> Heartbeat(int64_t task, const std::string&) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("heartbeat"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    if (auto it = f_.refused_leases_.find(task); it != f_.refused_leases_.end()) {
      return Status(msg::LeaseRefusal{task, it->second, ""}.code(), "refused by the test");
    }
    return msg::HeartbeatReply{f_.lease_ms_};
  }
  Result<msg::WorkerHeartbeatReply> HeartbeatAll(const msg::WorkerHeartbeat& beat) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("heartbeat_all"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    f_.last_beat_ = beat;
    msg::WorkerHeartbeatReply reply;
    reply.lease_ms = f_.lease_ms_;
    for (const msg::LeaseRef& l : beat.leases) {
      if (auto it = f_.refused_leases_.find(l.task); it != f_.refused_leases_.end()) {
        reply.refused.push_back({l.task, it->second, "refused by the test"});
      } else {
        reply.renewed.push_back(l.task);
      }
    }
    return reply;
  }
  Status Release(int64_t task, const std::string&) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("release"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    f_.releases_.push_back(task);
    f_.changed_.notify_all();
    return Status::Ok();
  }
  Status Complete(int64_t task, const msg::Completion& done) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("complete"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    f_.completions_.emplace_back(task, done);
    f_.changed_.notify_all();
    return Status::Ok();
  }
  Result<msg::UploadState> UploadState(int64_t task, const std::string& name,
                                       const std::string&) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("upload_state"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    const FakeCoordinator::Upload& u = f_.uploads_[{task, name}];
    return msg::UploadState{name, static_cast<int64_t>(u.bytes.size()), u.complete, u.sha256};
  }
  Status Upload(const client::routes::ArtifactPut& put, const std::string& path) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("upload"));
    int64_t received = 0;
    return f_.StoreUpload(put, path, std::nullopt, &received);
  }
  Result<msg::PartReceived> UploadPart(const client::routes::ArtifactPut& put,
                                       const std::string& path, uint64_t end) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("upload_part"));
    int64_t received = 0;
    KICKOFF_RETURN_IF_ERROR(f_.StoreUpload(put, path, end, &received));
    return msg::PartReceived{received};
  }
  Status Download(int64_t task, const std::string& name, const std::string& path) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("download"));
    std::string bytes;
    {
      std::unique_lock<std::mutex> lock(f_.mu_);
      f_.changed_.wait(lock, [this] { return !f_.hold_downloads_; });
      auto it = f_.stored_.find({task, name});
      if (it == f_.stored_.end()) {
        return Status::NotFound("no artifact " + name + " of task " + std::to_string(task));
      }
      bytes = it->second;
    }
    std::ofstream(path + ".part", std::ios::binary) << bytes;
    std::filesystem::rename(path + ".part", path);
    return Status::Ok();
  }
  Result<msg::ArtifactInfo> ArtifactInfo(int64_t task, const std::string& name) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("artifact_info"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    if (auto it = f_.shared_.find({task, name}); it != f_.shared_.end()) {
      return it->second;
    }
    auto it = f_.stored_.find({task, name});
    if (it == f_.stored_.end()) {
      return Status::NotFound("no artifact " + name + " of task " + std::to_string(task));
    }
    return msg::ArtifactInfo{
        name, static_cast<int64_t>(it->second.size()), Sha256Hex(it->second), "data", "", "digest"};
  }
  Result<msg::Health> Health() override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("health"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    return msg::Health{true, f_.artifact_root_};
  }
  Result<msg::UiCode> UiCode() override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("ui_code"));
    return msg::UiCode{std::string(32, 'c'), 300};
  }
  Result<msg::DatasetList> Datasets(const client::routes::DatasetQuery&) override {
    KICKOFF_RETURN_IF_ERROR(f_.Enter("datasets"));
    std::lock_guard<std::mutex> lock(f_.mu_);
    return f_.datasets_;
  }

  // The CLI's calls are tested against the real kickoffd (tests/integration).
  Result<msg::Submitted> Submit(const nlohmann::json&) override { return NotServed("submit"); }
  Result<msg::BatchList> Batches(int64_t, const std::optional<std::string>&) override {
    return NotServed("batches");
  }
  Result<msg::BatchStatus> Batch(const std::string&) override { return NotServed("batch"); }
  Result<msg::BatchResults> Results(const std::string&) override { return NotServed("results"); }
  Result<msg::BatchChanged> ChangeBatch(const std::string&, const std::string& action,
                                        const std::string&) override {
    return NotServed(action);
  }
  Result<msg::ModelList> Models(const client::routes::ModelQuery&) override {
    return NotServed("models");
  }

 private:
  static Status NotServed(const std::string& call) {
    return Status::Internal("FakeCoordinator serves the worker's calls, not " + call);
  }

  FakeCoordinator& f_;
};

void FakeCoordinator::Queue(msg::LeasedTask task) {
  std::lock_guard<std::mutex> lock(mu_);
  queued_.push_back(std::move(task));
}

void FakeCoordinator::QueueRefused(msg::RefusedTask refused) {
  std::lock_guard<std::mutex> lock(mu_);
  refused_.push_back(std::move(refused));
}

void FakeCoordinator::Store(int64_t task, const std::string& name, std::string bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  stored_[{task, name}] = std::move(bytes);
}

void FakeCoordinator::SetDatasets(msg::DatasetList datasets) {
  std::lock_guard<std::mutex> lock(mu_);
  datasets_ = std::move(datasets);
}

void FakeCoordinator::SetLeaseMs(int64_t lease_ms) {
  std::lock_guard<std::mutex> lock(mu_);
  lease_ms_ = lease_ms;
}

void FakeCoordinator::StoreShared(int64_t task, msg::ArtifactInfo info) {
  std::lock_guard<std::mutex> lock(mu_);
  shared_[{task, info.name}] = std::move(info);
}

void FakeCoordinator::SetArtifactRoot(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  artifact_root_ = id;
}

void FakeCoordinator::HoldDownloads(bool hold) {
  std::lock_guard<std::mutex> lock(mu_);
  hold_downloads_ = hold;
  changed_.notify_all();
}

void FakeCoordinator::RefuseLease(int64_t task, const std::string& error) {
  std::lock_guard<std::mutex> lock(mu_);
  refused_leases_[task] = error;
}

msg::WorkerHeartbeat FakeCoordinator::LastBeat() const {
  std::lock_guard<std::mutex> lock(mu_);
  return last_beat_;
}

void FakeCoordinator::FailNext(const std::string& call, int n, Status status) {
  std::lock_guard<std::mutex> lock(mu_);
  failing_[call] = {n, std::move(status)};
}

int FakeCoordinator::Calls(const std::string& call) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = calls_.find(call);
  return it == calls_.end() ? 0 : it->second;
}

std::vector<std::pair<int64_t, msg::Completion>> FakeCoordinator::Completions() const {
  std::lock_guard<std::mutex> lock(mu_);
  return completions_;
}

std::map<std::pair<int64_t, std::string>, FakeCoordinator::Upload> FakeCoordinator::Uploads()
    const {
  std::lock_guard<std::mutex> lock(mu_);
  return uploads_;
}

std::vector<int64_t> FakeCoordinator::Releases() const {
  std::lock_guard<std::mutex> lock(mu_);
  return releases_;
}

bool FakeCoordinator::WaitUntil(const std::function<bool()>& pred,
                                std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    lock.unlock();
    const bool reached = pred();  // it may call the fake's accessors
    lock.lock();
    if (reached) {
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return false;
    }
    changed_.wait_for(lock, std::chrono::milliseconds(10));
  }
}

client::ApiFactory FakeCoordinator::Factory() {
  return [this]() -> std::unique_ptr<client::CoordinatorApi> {
    return std::make_unique<Connection>(*this);
  };
}

Status FakeCoordinator::Enter(const std::string& call) {
  std::lock_guard<std::mutex> lock(mu_);
  ++calls_[call];
  changed_.notify_all();
  auto it = failing_.find(call);
  if (it == failing_.end() || it->second.first <= 0) {
    return Status::Ok();
  }
  --it->second.first;
  return it->second.second;
}

Status FakeCoordinator::StoreUpload(const client::routes::ArtifactPut& put, const std::string& path,
                                    std::optional<uint64_t> end, int64_t* received) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::IoError(path + ": cannot be read");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  std::string bytes = ss.str();
  if (end) {
    bytes.resize(std::min<size_t>(bytes.size(), *end));
  }
  std::lock_guard<std::mutex> lock(mu_);
  Upload& u = uploads_[{put.task, put.name}];
  if (put.offset > static_cast<int64_t>(u.bytes.size())) {
    return Status::FailedPrecondition("upload of " + put.name + " starts past what arrived");
  }
  u.bytes = u.bytes.substr(0, static_cast<size_t>(put.offset)) +
            bytes.substr(std::min<size_t>(bytes.size(), static_cast<size_t>(put.offset)));
  u.complete = !put.partial;
  u.sha256 = put.sha256.value_or("");
  *received = static_cast<int64_t>(u.bytes.size());
  changed_.notify_all();
  return Status::Ok();
}

}  // namespace kickoff::testing
