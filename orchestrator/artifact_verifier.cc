#include "orchestrator/artifact_verifier.h"

#include "core/sha256.h"

namespace kickoff::orchestrator {

ArtifactVerifier::ArtifactVerifier(Done done, size_t max_queued)
    : done_(std::move(done)), max_queued_(max_queued), thread_([this] { Loop(); }) {}

ArtifactVerifier::~ArtifactVerifier() { Stop(); }

bool ArtifactVerifier::Submit(Job job) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ || jobs_.size() >= max_queued_) {
      ++dropped_;
      return false;
    }
    jobs_.push_back(std::move(job));
  }
  cv_.notify_one();
  return true;
}

void ArtifactVerifier::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
}

ArtifactVerifier::Counters ArtifactVerifier::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return {static_cast<int64_t>(jobs_.size()), dropped_};
}

void ArtifactVerifier::Loop() {
  while (true) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (stopping_) {
        return;
      }
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    done_(VerifyArtifact(job));
  }
}

ArtifactVerifier::Outcome VerifyArtifact(const ArtifactVerifier::Job& job) {
  Result<FileDigest> d = Sha256File(job.path);
  if (!d.ok()) {
    return {job, "", d.status().message()};
  }
  if (d->size != job.size || d->sha256 != job.sha256) {
    return {job, "mismatch",
            job.path + " has " + std::to_string(d->size) + " bytes with sha256 " + d->sha256 +
                ", recorded " + std::to_string(job.size) + " bytes with " + job.sha256};
  }
  return {job, "digest", ""};
}

}  // namespace kickoff::orchestrator
