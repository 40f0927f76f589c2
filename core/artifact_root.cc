#include "core/artifact_root.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/names.h"
#include "core/secret.h"

namespace kickoff::artifact_root {
namespace {

namespace fs = std::filesystem;

bool IsId(const std::string& s) {
  if (s.size() != 32) {
    return false;
  }
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::string NumberedName(char prefix, int64_t n) {
  // Appended, not "b" + to_string(n): GCC 12 at -O3 warns (-Wrestrict) on that temporary.
  std::string s(1, prefix);
  s += std::to_string(n);
  return s;
}

std::string AttemptDir(int64_t batch, int64_t task, std::string_view attempt_id) {
  std::string dir = NumberedName('b', batch);
  dir += '/';
  dir += NumberedName('t', task);
  dir += '/';
  dir += attempt_id;
  return dir;
}

std::string PathOf(int64_t batch, int64_t task, std::string_view attempt_id,
                   std::string_view name) {
  return AttemptDir(batch, task, attempt_id) + "/" + std::string(name);
}

std::optional<int64_t> NumberedDir(std::string_view component, char prefix) {
  if (component.size() < 2 || component.size() > 20 || component[0] != prefix ||
      component[1] == '0') {
    return std::nullopt;
  }
  int64_t n = 0;
  const char* end = component.data() + component.size();
  const auto [at, err] = std::from_chars(component.data() + 1, end, n);
  if (err != std::errc() || at != end || n <= 0) {
    return std::nullopt;
  }
  return n;
}

std::optional<Parsed> Parse(std::string_view path) {
  std::string_view parts[4];
  for (int i = 0; i < 4; ++i) {
    const size_t slash = path.find('/');
    if ((i < 3) != (slash != std::string_view::npos)) {
      return std::nullopt;  // fewer or more than four components
    }
    parts[i] = path.substr(0, slash);
    path = i < 3 ? path.substr(slash + 1) : std::string_view();
  }
  const std::optional<int64_t> batch = NumberedDir(parts[0], 'b');
  const std::optional<int64_t> task = NumberedDir(parts[1], 't');
  if (!batch || !task || !IsSafeFileName(parts[2]) || !IsSafeFileName(parts[3])) {
    return std::nullopt;
  }
  return Parsed{*batch, *task, std::string(parts[2]), std::string(parts[3])};
}

Result<std::string> ReadId(const std::string& dir) {
  const std::string path = dir + "/" + std::string(kIdFile);
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return Status::NotFound(path +
                            " does not exist: kickoffd has not been started with this "
                            "artifact root");
  }
  std::ifstream in(path);
  std::string id;
  if (!(in >> id)) {
    return Status::IoError(path + ": cannot be read");
  }
  if (!IsId(id)) {
    return Status::InvalidArgument(path + ": not an artifact root's id (32 hex digits)");
  }
  return id;
}

Result<std::string> OpenOrCreate(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return Status::IoError(dir + ": " + ec.message());
  }
  Result<std::string> have = ReadId(dir);
  if (have.ok() || have.status().code() != StatusCode::kNotFound) {
    return have;
  }
  const std::string id = RandomHex(16);
  // Written to a file of its own, then linked into place: two kickoffds
  // starting at once on one root (a mistake) agree on the first id.
  const std::string final_path = dir + "/" + std::string(kIdFile);
  const std::string tmp = final_path + "." + id + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    return Status::IoError(tmp + ": " + std::strerror(errno));
  }
  const std::string line = id + "\n";
  const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) &&
                  ::fsync(fd) == 0;
  ::close(fd);
  const bool linked = ok && ::link(tmp.c_str(), final_path.c_str()) == 0;
  const int link_errno = errno;
  ::unlink(tmp.c_str());
  if (!linked && !(ok && link_errno == EEXIST)) {
    return Status::IoError(final_path +
                           ": cannot write the root's id: " + std::strerror(ok ? link_errno : EIO));
  }
  return ReadId(dir);
}

}  // namespace kickoff::artifact_root
