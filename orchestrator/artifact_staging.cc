#include "orchestrator/artifact_staging.h"

#include <charconv>
#include <filesystem>

#include "core/durable.h"
#include "core/failpoint.h"
#include "core/names.h"
#include "core/rooted_fs.h"
#include "core/strict_json.h"

namespace kickoff::orchestrator {
namespace fs = std::filesystem;

ArtifactStaging::ArtifactStaging(DataDir dir, int64_t max_upload_bytes, LiveAttempt live)
    : dir_(std::move(dir)), max_upload_bytes_(max_upload_bytes), live_(std::move(live)) {}

void ArtifactStaging::Forget(const std::string& prefix) {
  for (auto it = staged_digests_.lower_bound(prefix);
       it != staged_digests_.end() && it->first.rfind(prefix, 0) == 0;) {
    it = staged_digests_.erase(it);
  }
  for (auto it = upload_owners_.lower_bound(prefix);
       it != upload_owners_.end() && it->first.rfind(prefix, 0) == 0;) {
    it = upload_owners_.erase(it);
  }
  for (auto it = part_hashes_.lower_bound(prefix);
       it != part_hashes_.end() && it->first.rfind(prefix, 0) == 0;) {
    it = part_hashes_.erase(it);
  }
}

int64_t ArtifactStaging::DropStale(std::optional<int64_t> task_id) {
  // Through descriptors, as everything removed under kickoffd's directories
  // (core/rooted_fs.h): a link on the way is removed or refused, never
  // followed.
  Result<rooted::Fd> data = rooted::OpenRoot(dir_.root(), "the data directory");
  Result<rooted::Fd> root = data.ok() ? rooted::OpenDir(*data, DataDir::kStaging) : data.status();
  if (!root.ok()) {
    return 0;
  }
  std::vector<std::string> task_dirs;
  if (task_id) {
    task_dirs.push_back(std::to_string(*task_id));
  } else if (Result<std::vector<std::string>> names = rooted::List(*root); names.ok()) {
    task_dirs = *std::move(names);
  }
  int64_t dropped = 0;
  for (const std::string& name : task_dirs) {
    int64_t id = 0;
    const auto [end, err] = std::from_chars(name.data(), name.data() + name.size(), id);
    if (err != std::errc() || end != name.data() + name.size()) {
      continue;  // not a task's: not ours to remove
    }
    Result<rooted::Fd> dir = rooted::OpenDir(*root, name);
    Result<std::optional<std::string>> live = live_(id);
    if (!dir.ok() || (!live.ok() && live.status().code() != StatusCode::kNotFound)) {
      continue;  // not there, or the queue could not say: keep it
    }
    Result<std::vector<std::string>> attempts = rooted::List(*dir);
    for (const std::string& attempt : attempts.ok() ? *attempts : std::vector<std::string>{}) {
      if (live.ok() && *live == attempt) {
        continue;
      }
      (void)rooted::RemoveTree(*dir, attempt);
      Forget(dir_.StagingOf(id, attempt) + "/");
      ++dropped;
    }
    rooted::RemoveIfEmpty(*root, name);
  }
  counters_.attempts_dropped += dropped;
  return dropped;
}

Result<std::string> ArtifactStaging::LiveStagingDir(int64_t task_id,
                                                    const std::string& attempt_id) {
  if (!IsSafeFileName(attempt_id)) {
    return Status::InvalidArgument("bad attempt id");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::optional<std::string> live, live_(task_id));
  if (live != attempt_id) {
    return Status::FailedPrecondition("stale attempt: task " + std::to_string(task_id) +
                                      " is not leased under attempt '" + attempt_id + "'");
  }
  return dir_.StagingOf(task_id, attempt_id);
}

Result<FileDigest> ArtifactStaging::DigestOf(int64_t task_id, const std::string& path,
                                             const std::string& name) {
  if (auto it = staged_digests_.find(path); it != staged_digests_.end()) {
    return it->second;
  }
  Result<FileDigest> read = Sha256File(path);  // staged before a restart
  if (!read.ok()) {
    return Status::IoError("staged artifact " + name + " of task " + std::to_string(task_id) +
                           " cannot be read");
  }
  staged_digests_[path] = *read;
  return *read;
}

Result<ArtifactStaging::UploadSlot> ArtifactStaging::BeginUpload(int64_t task_id,
                                                                 const std::string& attempt_id,
                                                                 const std::string& name,
                                                                 int64_t declared_size,
                                                                 int64_t offset) {
  if (declared_size < 0 || declared_size > max_upload_bytes_) {
    return Status::ResourceExhausted("an artifact may have at most " +
                                     std::to_string(max_upload_bytes_) + " bytes");
  }
  if (offset < 0 || offset > declared_size) {
    return Status::InvalidArgument("offset " + std::to_string(offset) +
                                   " is outside the declared size " +
                                   std::to_string(declared_size));
  }
  return ClaimPart(task_id, attempt_id, name, offset, false);
}

Result<ArtifactStaging::UploadSlot> ArtifactStaging::BeginPartialUpload(
    int64_t task_id, const std::string& attempt_id, const std::string& name, int64_t offset,
    int64_t length) {
  if (offset < 0 || length < 0 || offset > max_upload_bytes_ - length) {
    return Status::ResourceExhausted("an artifact may have at most " +
                                     std::to_string(max_upload_bytes_) + " bytes");
  }
  return ClaimPart(task_id, attempt_id, name, offset, true);
}

Result<ArtifactStaging::UploadSlot> ArtifactStaging::ClaimPart(int64_t task_id,
                                                               const std::string& attempt_id,
                                                               const std::string& name,
                                                               int64_t offset, bool part) {
  if (!IsSafeFileName(name)) {
    return Status::InvalidArgument("artifact name \"" + name +
                                   "\" is not allowed (1-128 of [A-Za-z0-9_.-])");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::string dir, LiveStagingDir(task_id, attempt_id));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return Status::IoError(ec.message());
  }
  UploadSlot slot{dir + "/" + name + ".part", offset, ++next_claim_, nullptr};
  if (offset > 0) {
    const auto have = fs::file_size(slot.path, ec);
    if (ec || static_cast<int64_t>(have) < offset) {
      return Status::FailedPrecondition("cannot " + std::string(part ? "append to " : "resume ") +
                                        name + " at byte " + std::to_string(offset) +
                                        ": kickoffd has " + std::to_string(ec ? 0 : have) +
                                        " bytes of it");
    }
  }
  // A kept hash serves the one request that starts where it ends; any new
  // upload of the file makes it stale.
  if (auto it = part_hashes_.find(slot.path); it != part_hashes_.end()) {
    if (offset > 0 && it->second.bytes == offset) {
      slot.prefix = std::move(it->second.hash);
    }
    part_hashes_.erase(it);
  }
  upload_owners_[slot.path] = slot.claim;
  return slot;
}

bool ArtifactStaging::OwnsUpload(const UploadSlot& slot) const {
  auto it = upload_owners_.find(slot.path);
  return it != upload_owners_.end() && it->second == slot.claim;
}

void ArtifactStaging::AbandonUpload(const UploadSlot& slot, bool keep_part) {
  if (!OwnsUpload(slot)) {
    return;  // a newer upload of the file has it
  }
  upload_owners_.erase(slot.path);
  if (!keep_part) {
    std::error_code ec;
    fs::remove(slot.path, ec);
  }
}

Status ArtifactStaging::ReleaseUpload(const UploadSlot& slot, int64_t reread) {
  if (!OwnsUpload(slot)) {
    return Status::FailedPrecondition(
        "this upload no longer owns its file: a newer upload of the artifact replaced it, or its "
        "attempt ended");
  }
  upload_owners_.erase(slot.path);
  counters_.bytes_reread += reread;
  return Status::Ok();
}

Status ArtifactStaging::EndPartialUpload(const UploadSlot& slot, std::shared_ptr<Sha256> hash,
                                         int64_t bytes, int64_t reread) {
  KICKOFF_RETURN_IF_ERROR(ReleaseUpload(slot, reread));
  KICKOFF_FAILPOINT("kickoffd.upload.part");
  if (part_hashes_.size() >= kMaxPartHashes) {
    part_hashes_.erase(part_hashes_.begin());  // its final upload reads the part again
  }
  part_hashes_[slot.path] = PartHash{bytes, std::move(hash)};
  ++counters_.parts_received;
  counters_.bytes_in_parts += bytes - slot.offset;
  return Status::Ok();
}

Status ArtifactStaging::FinishUpload(const UploadSlot& slot, const FileDigest& received,
                                     int64_t declared_size, const std::string& declared_sha256,
                                     int64_t reread) {
  KICKOFF_RETURN_IF_ERROR(ReleaseUpload(slot, reread));
  std::error_code ec;
  if (received.size != declared_size || received.sha256 != declared_sha256) {
    fs::remove(slot.path, ec);
    return Status::InvalidArgument("upload does not match: got " + std::to_string(received.size) +
                                   " bytes with sha256 " + received.sha256 + ", declared " +
                                   std::to_string(declared_size) + " bytes with " +
                                   declared_sha256);
  }
  KICKOFF_FAILPOINT("kickoffd.upload.received");
  // Durable before it is acknowledged: the completion that names it may be
  // committed on the strength of the answer (ArtifactStaging::Ready).
  std::string final_path = slot.path.substr(0, slot.path.size() - 5);  // drop ".part"
  if (Status st = SyncFile(slot.path); !st.ok()) {
    fs::remove(slot.path, ec);
    return st;
  }
  fs::rename(slot.path, final_path, ec);
  if (ec) {
    return Status::IoError("cannot store the upload of " +
                           fs::path(final_path).filename().string() + ": " + ec.message());
  }
  KICKOFF_RETURN_IF_ERROR(SyncDir(fs::path(final_path).parent_path().string()));
  KICKOFF_FAILPOINT("kickoffd.upload.stored");
  staged_digests_[final_path] = received;           // the completion need not read the file again
  if (slot.offset > 0 && slot.prefix == nullptr) {  // not the end of a file sent in parts
    ++counters_.uploads_resumed;
    counters_.bytes_resumed += slot.offset;
  }
  return Status::Ok();
}

Result<msg::UploadState> ArtifactStaging::UploadState(int64_t task_id,
                                                      const std::string& attempt_id,
                                                      const std::string& name) {
  if (!IsSafeFileName(name)) {
    return Status::InvalidArgument("artifact name \"" + name + "\" is not allowed");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::string dir, LiveStagingDir(task_id, attempt_id));
  const std::string stored = dir + "/" + name;
  std::error_code ec;
  if (fs::exists(stored, ec)) {
    KICKOFF_ASSIGN_OR_RETURN(FileDigest d, DigestOf(task_id, stored, name));
    return msg::UploadState{name, d.size, true, d.sha256};
  }
  const auto have = fs::file_size(stored + ".part", ec);
  return msg::UploadState{name, ec ? 0 : static_cast<int64_t>(have), false, ""};
}

Result<std::vector<db::ArtifactRow>> ArtifactStaging::Ready(int64_t task_id,
                                                            const std::string& attempt_id,
                                                            const std::vector<std::string>& names,
                                                            int64_t now_ms) {
  const std::string stage = dir_.StagingOf(task_id, attempt_id);
  const std::string rel_dir = DataDir::TaskArtifacts(task_id);
  std::vector<db::ArtifactRow> rows;
  std::error_code ec;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string staged = stage + "/" + names[i];
    if (!IsSafeFileName(names[i]) || !fs::is_regular_file(fs::symlink_status(staged, ec))) {
      return Status::InvalidArgument(JsonPointerAppend("/artifacts", i) + ": \"" + names[i] +
                                     "\" was not uploaded by this attempt");
    }
    KICKOFF_ASSIGN_OR_RETURN(FileDigest d, DigestOf(task_id, staged, names[i]));
    KICKOFF_FAILPOINT("kickoffd.complete.upload_ready");
    rows.push_back({task_id, names[i], d.size, d.sha256, rel_dir + "/" + names[i], now_ms});
  }
  return rows;
}

Status ArtifactStaging::Adopt(int64_t task_id, const std::string& attempt_id,
                              const std::vector<std::string>& names) {
  if (names.empty()) {
    return Status::Ok();
  }
  const std::string stage = dir_.StagingOf(task_id, attempt_id);
  const std::string rel_dir = DataDir::TaskArtifacts(task_id);
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir_.Path(rel_dir), ec))) {
    fs::create_directory(dir_.Path(rel_dir), ec);
    if (ec) {
      return Status::IoError(rel_dir + ": " + ec.message());
    }
    KICKOFF_RETURN_IF_ERROR(SyncDir(dir_.Artifacts()));
  }
  for (const std::string& name : names) {
    const std::string staged = stage + "/" + name;
    const std::string stored = rel_dir + "/" + name;
    if (!fs::exists(fs::symlink_status(staged, ec)) &&
        fs::exists(fs::symlink_status(dir_.Path(stored), ec))) {
      continue;  // moved before a crash
    }
    staged_digests_.erase(staged);
    fs::rename(staged, dir_.Path(stored), ec);
    if (ec) {
      return Status::IoError(stored + ": " + ec.message());
    }
    KICKOFF_FAILPOINT("kickoffd.complete.adopted");
  }
  return SyncDir(dir_.Path(rel_dir));
}

int64_t ArtifactStaging::RollForward(const StoredUploads& stored) {
  int64_t moved = 0;
  for (const fs::path& task_dir : ListDir(dir_.Staging())) {
    int64_t id = 0;
    const std::string name = task_dir.filename().string();
    const auto [end, err] = std::from_chars(name.data(), name.data() + name.size(), id);
    if (err != std::errc() || end != name.data() + name.size()) {
      continue;  // not a task's
    }
    for (const fs::path& attempt_dir : ListDir(task_dir)) {
      const std::string attempt = attempt_dir.filename().string();
      std::optional<std::vector<std::string>> names = stored(id, attempt);
      if (!names) {
        continue;
      }
      std::vector<std::string> left;
      std::error_code ec;
      for (const std::string& n : *names) {
        if (fs::exists(fs::symlink_status(attempt_dir / n, ec))) {
          left.push_back(n);
        }
      }
      if (!left.empty() && Adopt(id, attempt, left).ok()) {
        moved += static_cast<int64_t>(left.size());
      }
    }
  }
  return moved;
}

void ArtifactStaging::Clear(int64_t task_id) {
  Result<rooted::Fd> data = rooted::OpenRoot(dir_.root(), "the data directory");
  Result<rooted::Fd> root = data.ok() ? rooted::OpenDir(*data, DataDir::kStaging) : data.status();
  if (root.ok()) {
    (void)rooted::RemoveTree(*root, std::to_string(task_id));
  }
  Forget(dir_.StagingOf(task_id) + "/");
}

}  // namespace kickoff::orchestrator
