// ArtifactVerifier: hashes shared artifacts (shared_root.h) on a thread of
// its own, so that the daemon's I/O thread only checks their sizes. At
// 250 completions a second of 8.7 MB each a coordinator would have to hash
// 2.2 GB/s; one thread does less, so the queue is bounded: a job that does
// not fit is dropped (counted) and the artifact stays verified "size", to be
// queued again at the next start (Store::ListUnverified), and checked by
// whoever reads it (an extract task, a download's client).
//
// Each outcome is handed to `done` on the verifier's thread; the daemon's
// `done` posts it to the I/O thread, which records it. Stop() (or the
// destructor) ends the thread after the job at hand; jobs still queued stay
// "size" in the store.
#ifndef KICKOFF_ORCHESTRATOR_ARTIFACT_VERIFIER_H_
#define KICKOFF_ORCHESTRATOR_ARTIFACT_VERIFIER_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace kickoff::orchestrator {

class ArtifactVerifier {
 public:
  struct Job {
    int64_t task_id = 0;
    std::string name;
    std::string path;  // on disk
    int64_t size = 0;
    std::string sha256;
  };
  struct Outcome {
    Job job;
    // "digest" (the bytes have the recorded sha256), "mismatch" (they do
    // not, or the size changed), "" (the file could not be read: it stays
    // "size"; detail says why).
    std::string verified;
    std::string detail;
  };
  using Done = std::function<void(Outcome)>;

  ArtifactVerifier(Done done, size_t max_queued);
  ~ArtifactVerifier();
  ArtifactVerifier(const ArtifactVerifier&) = delete;
  ArtifactVerifier& operator=(const ArtifactVerifier&) = delete;

  // False when the queue is full or the verifier stopped (the job is dropped).
  bool Submit(Job job);
  void Stop();

  struct Counters {
    int64_t queued = 0;   // now
    int64_t dropped = 0;  // since start
  };
  Counters counters() const;

 private:
  void Loop();

  Done done_;
  size_t max_queued_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool stopping_ = false;
  int64_t dropped_ = 0;
  std::thread thread_;
};

// The outcome of hashing one job's file (what the verifier's thread does).
ArtifactVerifier::Outcome VerifyArtifact(const ArtifactVerifier::Job& job);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_ARTIFACT_VERIFIER_H_
