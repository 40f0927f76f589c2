// The data directory of kickoffd (--data DIR), in one place: what it holds
// and where. Artifact paths stored in the database are relative to DIR.
//
//   DIR/kickoff.db                           the queue and the results (SQLite, WAL)
//   DIR/kickoffd.lock                        held by the one kickoffd that serves DIR
//   DIR/kickoffd.addr                        HOST:PORT it listens on, while it does
//   DIR/token                                the API token (0600), made at the first start
//   DIR/artifacts/                           0700 when kickoffd creates it
//   DIR/artifacts/TASK/NAME                  the artifacts of a completed task
//   DIR/artifacts/staging/TASK/ATTEMPT/NAME  an attempt's verified upload (NAME.part while
//                                            it arrives), until the attempt completes or ends
#ifndef KICKOFF_ORCHESTRATOR_DATA_DIR_H_
#define KICKOFF_ORCHESTRATOR_DATA_DIR_H_

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace kickoff::orchestrator {

class DataDir {
 public:
  explicit DataDir(std::string root) : root_(std::move(root)) {}

  const std::string& root() const { return root_; }
  std::string Database() const { return root_ + "/kickoff.db"; }
  std::string Lock() const { return root_ + "/kickoffd.lock"; }
  std::string Address() const { return root_ + "/kickoffd.addr"; }
  std::string Token() const { return root_ + "/token"; }
  std::string Artifacts() const { return root_ + "/artifacts"; }
  // The staging area, relative to the root and on disk.
  static constexpr std::string_view kStaging = "artifacts/staging";
  std::string Staging() const { return root_ + "/" + std::string(kStaging); }
  std::string StagingOf(int64_t task) const { return Staging() + "/" + std::to_string(task); }
  std::string StagingOf(int64_t task, const std::string& attempt_id) const {
    return StagingOf(task) + "/" + attempt_id;
  }
  // A completed task's artifacts, as stored (relative to the root) and on disk.
  static std::string TaskArtifacts(int64_t task) { return "artifacts/" + std::to_string(task); }
  std::string Path(const std::string& stored) const { return root_ + "/" + stored; }

 private:
  std::string root_;
};

// The entries of a directory, listed before any is removed; none when it
// cannot be read. Never throws.
inline std::vector<std::filesystem::path> ListDir(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    out.push_back(it->path());
  }
  return out;
}

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_DATA_DIR_H_
