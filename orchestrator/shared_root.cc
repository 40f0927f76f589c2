#include "orchestrator/shared_root.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/artifact_root.h"
#include "core/names.h"
#include "core/strict_json.h"
#include "orchestrator/data_dir.h"

namespace kickoff::orchestrator {
namespace {

namespace fs = std::filesystem;

// What lstat says of path: "" when it is of the kind wanted (a directory,
// or a regular file), else why not.
std::string NotA(const std::string& path, bool directory, int64_t* size) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    return std::strerror(errno);
  }
  if (S_ISLNK(st.st_mode)) {
    return "a symbolic link";
  }
  if (directory ? !S_ISDIR(st.st_mode) : !S_ISREG(st.st_mode)) {
    return directory ? "not a directory" : "not a regular file";
  }
  if (size != nullptr) {
    *size = static_cast<int64_t>(st.st_size);
  }
  return "";
}

}  // namespace

Result<SharedRoot> SharedRoot::Open(const std::string& dir) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(dir, ec);
  if (ec) {
    return Status::IoError(dir + ": " + ec.message());
  }
  const std::string root = absolute.lexically_normal().string();
  KICKOFF_ASSIGN_OR_RETURN(std::string id, artifact_root::OpenOrCreate(root));
  return SharedRoot(root, std::move(id));
}

Result<db::ArtifactRow> SharedRoot::Check(const msg::SharedArtifact& a, size_t i, int64_t batch,
                                          int64_t task, const std::string& attempt_id,
                                          int64_t now_ms) const {
  const std::string at = JsonPointerAppend("/shared_artifacts", i);
  if (!IsSafeFileName(a.name)) {
    return Status::InvalidArgument(at + "/name: \"" + a.name +
                                   "\" is not allowed (1-128 of [A-Za-z0-9_.-])");
  }
  const std::string want = artifact_root::PathOf(batch, task, attempt_id, a.name);
  if (a.path != want) {
    return Status::InvalidArgument(at + "/path: \"" + a.path + "\" is not \"" + want +
                                   "\", this attempt's place for " + a.name);
  }
  // Each directory on the way and the file itself, without following links:
  // nothing outside the root is recorded through a link a worker made.
  // Messages name paths in the root, never kickoffd's own.
  std::string rel;
  const std::string parts[] = {artifact_root::NumberedName('b', batch),
                               artifact_root::NumberedName('t', task), attempt_id};
  for (const std::string& part : parts) {
    rel += (rel.empty() ? "" : "/") + part;
    if (std::string why = NotA(dir_ + "/" + rel, true, nullptr); !why.empty()) {
      return Status::InvalidArgument(at + ": " + rel + " in kickoffd's artifact root: " + why +
                                     " (is its --artifact-root the directory the worker wrote "
                                     "to?)");
    }
  }
  int64_t size = 0;
  if (std::string why = NotA(dir_ + "/" + want, false, &size); !why.empty()) {
    return Status::InvalidArgument(at + ": " + want + " in kickoffd's artifact root: " + why);
  }
  if (size != a.size) {
    return Status::InvalidArgument(at + "/size: " + want + " has " + std::to_string(size) +
                                   " bytes, not the declared " + std::to_string(a.size));
  }
  db::ArtifactRow row{task, a.name, a.size, a.sha256, want, now_ms};
  row.location = "shared";
  row.verified = "size";
  return row;
}

int64_t SharedRoot::DropStale(int64_t batch, int64_t task_id, const Keep& keep) {
  const fs::path task_dir = fs::path(dir_) / artifact_root::NumberedName('b', batch) /
                            artifact_root::NumberedName('t', task_id);
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(task_dir, ec))) {
    return 0;
  }
  const std::optional<std::set<std::string>> kept = keep(batch, task_id);
  if (!kept) {
    return 0;
  }
  int64_t dropped = 0;
  for (const fs::path& attempt_dir : ListDir(task_dir)) {
    std::string attempt = attempt_dir.filename().string();
    if (kept->count(attempt) != 0) {
      continue;
    }
    fs::remove_all(attempt_dir, ec);  // a link is removed, not followed
    ++dropped;
  }
  if (fs::is_empty(task_dir, ec)) {
    fs::remove(task_dir, ec);
  }
  attempts_dropped_ += dropped;
  return dropped;
}

int64_t SharedRoot::DropStaleUnder(std::optional<int64_t> batch, const Keep& keep) {
  std::vector<int64_t> batches;
  if (batch) {
    batches.push_back(*batch);
  } else {
    for (const fs::path& p : ListDir(dir_)) {
      if (std::optional<int64_t> b = artifact_root::NumberedDir(p.filename().string(), 'b')) {
        batches.push_back(*b);
      }
    }
  }
  int64_t dropped = 0;
  for (int64_t b : batches) {
    const fs::path batch_dir = fs::path(dir_) / artifact_root::NumberedName('b', b);
    for (const fs::path& p : ListDir(batch_dir)) {
      if (std::optional<int64_t> t = artifact_root::NumberedDir(p.filename().string(), 't')) {
        dropped += DropStale(b, *t, keep);
      }
    }
  }
  return dropped;
}

}  // namespace kickoff::orchestrator
