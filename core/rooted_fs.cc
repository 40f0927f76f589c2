#include "core/rooted_fs.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/sha256.h"

namespace kickoff::rooted {
namespace {

constexpr int kMaxDepth = 16;

// rel split into its components; nullopt when one is empty, "." or "..".
std::optional<std::vector<std::string>> Components(std::string_view rel) {
  std::vector<std::string> out;
  if (rel.empty()) {
    return out;
  }
  size_t start = 0;
  while (true) {
    const size_t slash = rel.find('/', start);
    const std::string_view part =
        rel.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
    if (part.empty() || part == "." || part == ".." || part.find('\0') != std::string_view::npos) {
      return std::nullopt;
    }
    out.emplace_back(part);
    if (slash == std::string_view::npos) {
      return out;
    }
    start = slash + 1;
  }
}

// What a stat's mode is, in words, for a refusal.
std::string KindOf(mode_t mode) {
  if (S_ISLNK(mode)) {
    return "a symbolic link";
  }
  if (S_ISFIFO(mode)) {
    return "a FIFO";
  }
  if (S_ISSOCK(mode)) {
    return "a socket";
  }
  if (S_ISCHR(mode) || S_ISBLK(mode)) {
    return "a device node";
  }
  if (S_ISDIR(mode)) {
    return "a directory";
  }
  return "not a regular file";
}

Status FromErrno(int e, const std::string& rel, const std::string& part) {
  const std::string where = part == rel ? rel : rel + " (at " + part + ")";
  if (e == ENOENT) {
    return Status::NotFound(where + ": no such file or directory");
  }
  if (e == ELOOP) {
    return Status::FailedPrecondition(where + ": a symbolic link");
  }
  if (e == ENOTDIR) {
    return Status::FailedPrecondition(where + ": not a directory");
  }
  return Status::IoError(where + ": " + std::strerror(e));
}

Status BadPath(std::string_view rel) {
  return Status::InvalidArgument("\"" + std::string(rel) +
                                 "\" is not a relative path of plain components");
}

// Opens the directories of parts[0, n) under dir, one by one.
Result<Fd> Walk(const Fd& dir, const std::vector<std::string>& parts, size_t n,
                const std::string& rel) {
  Fd at(::fcntl(dir.get(), F_DUPFD_CLOEXEC, 0));
  if (!at.valid()) {
    return Status::IoError(rel + ": " + std::strerror(errno));
  }
  std::string so_far;
  for (size_t i = 0; i < n; ++i) {
    so_far += (i == 0 ? "" : "/") + parts[i];
    Fd next(::openat(at.get(), parts[i].c_str(),
                     O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
    if (!next.valid()) {
      const int e = errno;
      struct stat st {};
      if ((e == ENOTDIR || e == ELOOP) &&
          ::fstatat(at.get(), parts[i].c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0) {
        return Status::FailedPrecondition(so_far + ": " +
                                          (S_ISREG(st.st_mode) ? "a file" : KindOf(st.st_mode)) +
                                          (S_ISLNK(st.st_mode) ? "" : ", not a directory"));
      }
      return FromErrno(e, rel, so_far);
    }
    at = std::move(next);
  }
  return at;
}

// Why st is not the file wanted; "" when it is.
std::string NotWanted(const struct stat& st, std::optional<int64_t> size) {
  if (!S_ISREG(st.st_mode)) {
    return KindOf(st.st_mode);
  }
  if (st.st_nlink != 1) {
    return "a file with " + std::to_string(st.st_nlink) + " links (a hard link)";
  }
  if (size && static_cast<int64_t>(st.st_size) != *size) {
    return std::to_string(st.st_size) + " bytes instead of the recorded " + std::to_string(*size);
  }
  return "";
}

// The parent of rel's last component opened, with that component's name.
Result<std::pair<Fd, std::string>> Parent(const Fd& dir, std::string_view rel) {
  std::optional<std::vector<std::string>> parts = Components(rel);
  if (!parts || parts->empty()) {
    return BadPath(rel);
  }
  const std::string r(rel);
  KICKOFF_ASSIGN_OR_RETURN(Fd parent, Walk(dir, *parts, parts->size() - 1, r));
  return std::make_pair(std::move(parent), parts->back());
}

Status RemoveAt(int dir, const std::string& name, int depth) {
  struct stat st {};
  if (::fstatat(dir, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
    return errno == ENOENT ? Status::Ok() : Status::IoError(name + ": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) {
    if (depth >= kMaxDepth) {
      return Status::FailedPrecondition(name + ": nested more than " + std::to_string(kMaxDepth) +
                                        " directories deep; left in place");
    }
    Fd sub(
        ::openat(dir, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
    if (sub.valid()) {
      KICKOFF_ASSIGN_OR_RETURN(std::vector<std::string> names, List(sub));
      for (const std::string& n : names) {
        KICKOFF_RETURN_IF_ERROR(RemoveAt(sub.get(), n, depth + 1));
      }
      if (::unlinkat(dir, name.c_str(), AT_REMOVEDIR) == 0 || errno == ENOENT) {
        return Status::Ok();
      }
      return Status::IoError(name + ": " + std::strerror(errno));
    }
    if (errno != ELOOP && errno != ENOTDIR) {
      return Status::IoError(name + ": " + std::strerror(errno));
    }
    // Swapped for a link or a file since the fstatat: removed as one.
  }
  if (::unlinkat(dir, name.c_str(), 0) == 0 || errno == ENOENT) {
    return Status::Ok();
  }
  return Status::IoError(name + ": " + std::strerror(errno));
}

}  // namespace

Fd::~Fd() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

Fd& Fd::operator=(Fd&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) {
      ::close(fd_);
    }
    fd_ = o.Release();
  }
  return *this;
}

Result<Fd> OpenRoot(const std::string& root, std::string_view what) {
  Fd fd(::open(root.c_str(), O_RDONLY | O_DIRECTORY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid()) {
    const int e = errno;
    const std::string m = std::string(what) + ": " + std::strerror(e);
    return e == ENOENT ? Status::NotFound(m) : Status::IoError(m);
  }
  return fd;
}

Result<Fd> OpenDir(const Fd& dir, std::string_view rel) {
  std::optional<std::vector<std::string>> parts = Components(rel);
  if (!parts) {
    return BadPath(rel);
  }
  return Walk(dir, *parts, parts->size(), std::string(rel));
}

Result<Found> CheckFile(const Fd& dir, std::string_view rel, std::optional<int64_t> size) {
  KICKOFF_ASSIGN_OR_RETURN(auto parent, Parent(dir, rel));
  struct stat st {};
  if (::fstatat(parent.first.get(), parent.second.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
    return FromErrno(errno, std::string(rel), std::string(rel));
  }
  if (std::string why = NotWanted(st, size); !why.empty()) {
    return Status::FailedPrecondition(std::string(rel) + ": " + why);
  }
  return Found{static_cast<int64_t>(st.st_size), static_cast<uint64_t>(st.st_nlink)};
}

Result<Opened> OpenFile(const Fd& dir, std::string_view rel, std::optional<int64_t> size) {
  const std::string r(rel);
  KICKOFF_ASSIGN_OR_RETURN(auto parent, Parent(dir, rel));
  struct stat before {};
  if (::fstatat(parent.first.get(), parent.second.c_str(), &before, AT_SYMLINK_NOFOLLOW) != 0) {
    return FromErrno(errno, r, r);
  }
  if (std::string why = NotWanted(before, size); !why.empty()) {
    return Status::FailedPrecondition(r + ": " + why);
  }
  Fd fd(::openat(parent.first.get(), parent.second.c_str(),
                 O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
  if (!fd.valid()) {
    return FromErrno(errno, r, r);
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) {
    return Status::IoError(r + ": " + std::strerror(errno));
  }
  if (st.st_dev != before.st_dev || st.st_ino != before.st_ino) {
    return Status::FailedPrecondition(r + ": replaced while it was being opened");
  }
  if (std::string why = NotWanted(st, size); !why.empty()) {
    return Status::FailedPrecondition(r + ": " + why);
  }
  return Opened{std::move(fd), static_cast<int64_t>(st.st_size)};
}

Result<std::vector<std::string>> List(const Fd& dir) {
  const int copy = ::fcntl(dir.get(), F_DUPFD_CLOEXEC, 0);
  DIR* d = copy < 0 ? nullptr : ::fdopendir(copy);
  if (d == nullptr) {
    const int e = errno;
    if (copy >= 0) {
      ::close(copy);
    }
    return Status::IoError(std::string("cannot list a directory: ") + std::strerror(e));
  }
  ::rewinddir(d);
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d)) {
    const std::string_view n(e->d_name);
    if (n != "." && n != "..") {
      names.emplace_back(n);
    }
  }
  ::closedir(d);
  return names;
}

Status RemoveTree(const Fd& dir, const std::string& name) {
  if (!Components(name) || name.find('/') != std::string::npos || name.empty()) {
    return BadPath(name);
  }
  return RemoveAt(dir.get(), name, 0);
}

void RemoveIfEmpty(const Fd& dir, const std::string& name) {
  struct stat st {};
  if (::fstatat(dir.get(), name.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISDIR(st.st_mode)) {
    (void)::unlinkat(dir.get(), name.c_str(), AT_REMOVEDIR);  // fails (ENOTEMPTY) unless empty
  }
}

int64_t SteadyMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Result<Digest> HashFile(const Fd& file, const std::atomic<bool>* stop, int64_t deadline_ms) {
  Sha256 h;
  Digest d;
  std::vector<char> buf(1 << 20);
  off_t offset = 0;
  while (true) {
    if (stop != nullptr && stop->load()) {
      return Status::Cancelled("stopped while hashing");
    }
    if (deadline_ms != 0 && SteadyMs() > deadline_ms) {
      return Status::Cancelled("took longer than its time limit (" + std::to_string(d.size) +
                               " bytes read)");
    }
    const ssize_t n = ::pread(file.get(), buf.data(), buf.size(), offset);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return Status::IoError(std::string("read: ") + std::strerror(errno));
    }
    if (n == 0) {
      break;
    }
    h.Update(std::string_view(buf.data(), static_cast<size_t>(n)));
    offset += n;
    d.size += n;
  }
  d.sha256 = h.HexDigest();
  return d;
}

}  // namespace kickoff::rooted
