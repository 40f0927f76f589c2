#include "orchestrator/shared_root.h"

#include <filesystem>

#include "core/artifact_root.h"
#include "core/names.h"
#include "core/strict_json.h"

namespace kickoff::orchestrator {
namespace {

namespace fs = std::filesystem;

// The names of the entries of dir that are "<prefix><n>", as numbers.
std::vector<int64_t> Numbered(const rooted::Fd& dir, char prefix) {
  std::vector<int64_t> out;
  Result<std::vector<std::string>> names = rooted::List(dir);
  for (const std::string& n : names.ok() ? *names : std::vector<std::string>{}) {
    if (std::optional<int64_t> v = artifact_root::NumberedDir(n, prefix)) {
      out.push_back(*v);
    }
  }
  return out;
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
  KICKOFF_ASSIGN_OR_RETURN(rooted::Fd fd, rooted::OpenRoot(root, root));
  return SharedRoot(root, std::move(id), std::move(fd));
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
  // nothing outside the root is recorded through a link a worker made, nor a
  // file with another name (a hard link) that could change under the record.
  // Messages name paths in the root, never kickoffd's own.
  Result<rooted::Found> found = rooted::CheckFile(fd_, want, std::nullopt);
  if (!found.ok()) {
    const bool missing = found.status().code() == StatusCode::kNotFound;
    return Status::InvalidArgument(
        at + ": " + found.status().message() + " in kickoffd's artifact root" +
        (missing ? " (is its --artifact-root the directory the worker wrote to?)" : ""));
  }
  if (found->size != a.size) {
    return Status::InvalidArgument(at + "/size: " + want + " has " + std::to_string(found->size) +
                                   " bytes, not the declared " + std::to_string(a.size));
  }
  db::ArtifactRow row{task, a.name, a.size, a.sha256, want, now_ms};
  row.location = "shared";
  row.verified = "size";
  return row;
}

int64_t SharedRoot::DropStale(int64_t batch, int64_t task_id, const Keep& keep) {
  // Through descriptors: a batch or task directory that is a link is not
  // ours (never followed), and an attempt's directory is removed without
  // following anything in it.
  const std::string task_name = artifact_root::NumberedName('t', task_id);
  Result<rooted::Fd> batch_dir = rooted::OpenDir(fd_, artifact_root::NumberedName('b', batch));
  Result<rooted::Fd> task_dir =
      batch_dir.ok() ? rooted::OpenDir(*batch_dir, task_name) : batch_dir.status();
  if (!task_dir.ok()) {
    return 0;
  }
  const std::optional<std::set<std::string>> kept = keep(batch, task_id);
  Result<std::vector<std::string>> attempts = rooted::List(*task_dir);
  if (!kept || !attempts.ok()) {
    return 0;
  }
  int64_t dropped = 0;
  for (const std::string& attempt : *attempts) {
    if (kept->count(attempt) != 0) {
      continue;
    }
    (void)rooted::RemoveTree(*task_dir, attempt);  // what cannot go stays, harmless
    ++dropped;
  }
  rooted::RemoveIfEmpty(*batch_dir, task_name);
  attempts_dropped_ += dropped;
  return dropped;
}

int64_t SharedRoot::DropStaleUnder(std::optional<int64_t> batch, const Keep& keep) {
  const std::vector<int64_t> batches = batch ? std::vector<int64_t>{*batch} : Numbered(fd_, 'b');
  int64_t dropped = 0;
  for (int64_t b : batches) {
    Result<rooted::Fd> batch_dir = rooted::OpenDir(fd_, artifact_root::NumberedName('b', b));
    if (!batch_dir.ok()) {
      continue;  // gone, or a link: not ours
    }
    for (int64_t t : Numbered(*batch_dir, 't')) {
      dropped += DropStale(b, t, keep);
    }
  }
  return dropped;
}

}  // namespace kickoff::orchestrator
