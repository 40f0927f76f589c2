// ArtifactVerifier: hashes shared artifacts (shared_root.h) on a thread of
// its own, so that the daemon's I/O thread only checks their sizes. At
// 250 completions a second of 8.7 MB each a coordinator would have to hash
// 2.2 GB/s; one thread does less, so the queue is bounded: a job that does
// not fit is dropped (counted) and the artifact stays verified "size", to be
// queued again at the next start (Store::ListUnverified), and checked by
// whoever reads it (an extract task, a download's client).
//
// The files are reached through the root's descriptor without following
// links and opened without blocking (core/rooted_fs.h): a FIFO, a socket, a
// device, a link or a hard link in an artifact's place is never opened and
// is found "mismatch" (what is there is not the recorded file). A file that
// takes longer than its time limit to read (Limits) is given up, left
// "size", and the verifier goes on with the next.
//
// Each outcome is handed to `done` on the verifier's thread; the daemon's
// `done` posts it to the I/O thread, which records it. Stop() (or the
// destructor) ends the thread after the read at hand (at most 1 MiB), and
// waits for that at most stop_wait: a thread stuck in a read of a hung
// filesystem is left behind (detached, never calling `done` again), so that
// it can never keep the process from exiting. Jobs still queued stay "size"
// in the store.
#ifndef KICKOFF_ORCHESTRATOR_ARTIFACT_VERIFIER_H_
#define KICKOFF_ORCHESTRATOR_ARTIFACT_VERIFIER_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "core/rooted_fs.h"

namespace kickoff::orchestrator {

class ArtifactVerifier {
 public:
  struct Job {
    int64_t task_id = 0;
    std::string name;
    std::string path;  // relative to the root
    int64_t size = 0;
    std::string sha256;
  };
  struct Outcome {
    Job job;
    // "digest" (the bytes have the recorded sha256), "mismatch" (they do
    // not, the size changed, or something else is in the file's place), ""
    // (the file could not be read, or not in time: it stays "size"; detail
    // says why).
    std::string verified;
    std::string detail;
  };
  using Done = std::function<void(Outcome)>;
  struct Limits {
    // A file's time limit: base + size / bytes_per_ms.
    int64_t base_ms = 30'000;
    int64_t bytes_per_ms = 10'000;  // 10 MB/s, a slow network filesystem
    std::chrono::milliseconds stop_wait{2'000};
  };

  // root: the directory the jobs' paths are relative to (duplicated).
  ArtifactVerifier(const rooted::Fd& root, Done done, size_t max_queued, Limits limits);
  ArtifactVerifier(const rooted::Fd& root, Done done, size_t max_queued)
      : ArtifactVerifier(root, std::move(done), max_queued, Limits{}) {}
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
  // What the thread shares with the object: it outlives a detached thread.
  struct State;
  static void Loop(std::shared_ptr<State> s);

  std::shared_ptr<State> state_;
};

// The outcome of hashing one job's file under root (what the verifier's
// thread does), stopping early when `stop` turns true or deadline_ms (steady
// milliseconds, 0 = none) passes.
ArtifactVerifier::Outcome VerifyArtifact(const rooted::Fd& root, const ArtifactVerifier::Job& job,
                                         const std::atomic<bool>* stop = nullptr,
                                         int64_t deadline_ms = 0);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_ARTIFACT_VERIFIER_H_
