#include "orchestrator/artifact_verifier.h"

#include <fcntl.h>

#include <algorithm>
#include <thread>

namespace kickoff::orchestrator {

struct ArtifactVerifier::State {
  rooted::Fd root;
  Done done;
  size_t max_queued = 0;
  Limits limits;
  mutable std::mutex mu;
  std::condition_variable cv;
  std::deque<Job> jobs;
  std::atomic<bool> stopping = false;
  bool exited = false;  // under mu: the thread left its loop
  int64_t dropped = 0;
  std::mutex done_mu;  // held while `done` runs; Stop() takes it to end the calls
};

ArtifactVerifier::ArtifactVerifier(const rooted::Fd& root, Done done, size_t max_queued,
                                   Limits limits)
    : state_(std::make_shared<State>()) {
  state_->root = rooted::Fd(::fcntl(root.get(), F_DUPFD_CLOEXEC, 0));
  state_->done = std::move(done);
  state_->max_queued = max_queued;
  state_->limits = limits;
  std::thread(Loop, state_).detach();
}

ArtifactVerifier::~ArtifactVerifier() { Stop(); }

bool ArtifactVerifier::Submit(Job job) {
  {
    std::lock_guard<std::mutex> lock(state_->mu);
    if (state_->stopping || state_->jobs.size() >= state_->max_queued) {
      ++state_->dropped;
      return false;
    }
    state_->jobs.push_back(std::move(job));
  }
  state_->cv.notify_one();
  return true;
}

void ArtifactVerifier::Stop() {
  {
    std::lock_guard<std::mutex> lock(state_->mu);
    state_->stopping = true;
  }
  state_->cv.notify_all();
  {
    // After this, `done` is never called again: a call under way ends first.
    std::lock_guard<std::mutex> lock(state_->done_mu);
  }
  std::unique_lock<std::mutex> lock(state_->mu);
  state_->cv.wait_for(lock, state_->limits.stop_wait, [this] { return state_->exited; });
}

ArtifactVerifier::Counters ArtifactVerifier::counters() const {
  std::lock_guard<std::mutex> lock(state_->mu);
  return {static_cast<int64_t>(state_->jobs.size()), state_->dropped};
}

void ArtifactVerifier::Loop(std::shared_ptr<State> s) {
  while (true) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(s->mu);
      s->cv.wait(lock, [&s] { return s->stopping || !s->jobs.empty(); });
      if (s->stopping) {
        s->exited = true;
        s->cv.notify_all();
        return;
      }
      job = std::move(s->jobs.front());
      s->jobs.pop_front();
    }
    const int64_t deadline = rooted::SteadyMs() + s->limits.base_ms +
                             job.size / std::max<int64_t>(1, s->limits.bytes_per_ms);
    Outcome outcome = VerifyArtifact(s->root, job, &s->stopping, deadline);
    std::lock_guard<std::mutex> lock(s->done_mu);
    if (!s->stopping) {
      s->done(std::move(outcome));
    }
  }
}

ArtifactVerifier::Outcome VerifyArtifact(const rooted::Fd& root, const ArtifactVerifier::Job& job,
                                         const std::atomic<bool>* stop, int64_t deadline_ms) {
  Result<rooted::Opened> f = rooted::OpenFile(root, job.path, job.size);
  if (!f.ok()) {
    // Something else in its place is damage; a file that cannot be reached
    // now (gone, a filesystem error) may be back later.
    const bool damaged = f.status().code() == StatusCode::kFailedPrecondition;
    return {job, damaged ? "mismatch" : "", f.status().message()};
  }
  Result<rooted::Digest> d = rooted::HashFile(f->fd, stop, deadline_ms);
  if (!d.ok()) {
    return {job, "", job.path + ": " + d.status().message()};
  }
  if (d->size != job.size || d->sha256 != job.sha256) {
    return {job, "mismatch",
            job.path + " has " + std::to_string(d->size) + " bytes with sha256 " + d->sha256 +
                ", recorded " + std::to_string(job.size) + " bytes with " + job.sha256};
  }
  return {job, "digest", ""};
}

}  // namespace kickoff::orchestrator
