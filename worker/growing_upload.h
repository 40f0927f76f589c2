// GrowingUpload: sends a file to kickoffd while it is still being written (a
// match's compressed log, which only grows while the match runs), in parts,
// so that once it is complete only its last part is left to send and to
// hash, here and in kickoffd (README, "Uploads in parts").
//
// Each part is a PUT .../artifacts/NAME?attempt_id=&offset=N&partial=1 of
// the bytes from N, what arrived so far, to the file's size then; a part is
// hashed once kickoffd has it. A part that cannot reach kickoffd is sent
// again from N next time (up to kMaxFailures in a row); a part refused, or
// a file that shrank or was replaced, stops the parts for good: Finish()
// then says so and the final upload sends and hashes the whole file, as it
// does without parts. Not thread-safe: one thread sends the parts, and
// calls Finish() after the last.
#ifndef KICKOFF_WORKER_GROWING_UPLOAD_H_
#define KICKOFF_WORKER_GROWING_UPLOAD_H_

#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "client/coordinator_api.h"
#include "client/routes.h"
#include "core/sha256.h"

namespace kickoff::worker {

class GrowingUpload {
 public:
  // where: the task, artifact name and attempt (its offset and partial are
  // set for each part); a part is sent once at least min_part bytes are new.
  GrowingUpload(std::string path, client::routes::ArtifactPut where, int64_t min_part);

  // Sends what was appended since the last part, when it is enough.
  void SendPart(client::CoordinatorApi& api);

  // With the file complete: the digest of all of it, hashing only what no
  // part sent; nullopt when the parts stopped (or none was sent). Call once.
  std::optional<FileDigest> Finish();

  int64_t sent() const { return sent_; }
  int parts() const { return parts_; }
  bool broken() const { return broken_; }
  // Why the parts stopped ("" while they go on).
  const std::string& why() const { return why_; }

 private:
  static constexpr int kMaxFailures = 5;
  void Stop(std::string why);
  // Feeds bytes [from, to) of the file to the hash; false when unreadable.
  bool HashRange(int64_t from, int64_t to);

  std::string path_;
  client::routes::ArtifactPut where_;
  int64_t min_part_;
  std::unique_ptr<Sha256> hash_ = std::make_unique<Sha256>();
  int64_t sent_ = 0;
  int parts_ = 0;
  int failures_ = 0;  // parts in a row that could not reach kickoffd
  ino_t inode_ = 0;
  dev_t device_ = 0;
  bool broken_ = false;
  std::string why_;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_GROWING_UPLOAD_H_
