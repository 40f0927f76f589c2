// Files and directories under a directory that kickoffd trusts (its data
// directory, the shared artifact root), reached from it component by
// component without ever following a link and without blocking: the one way
// kickoffd opens, hashes, serves or removes anything there.
//
// The root itself is the operator's choice and may be reached through a
// link; below it, every component is opened with openat(O_NOFOLLOW) relative
// to the descriptor of its parent, so a link anywhere on the way (a batch
// directory, an attempt directory, the file) is refused, and a component
// swapped between two steps is caught because each step goes through a
// descriptor, never a path string again. A file is looked at with
// fstatat(AT_SYMLINK_NOFOLLOW) before it is opened, so a FIFO, a socket or a
// device node is never opened at all; it is then opened with O_NONBLOCK and
// checked again with fstat (the same inode, a regular file, one link, the
// recorded size), so a swap in between is refused too.
//
// A relative path here is plain components joined by '/': none empty, none
// "." or "..". Anything else is InvalidArgument. Errors name the relative
// path and the component, never the root (messages reach clients).
// Thread-safe: no state but the descriptors a caller holds.
#ifndef KICKOFF_CORE_ROOTED_FS_H_
#define KICKOFF_CORE_ROOTED_FS_H_

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"

namespace kickoff::rooted {

// An owned file descriptor, closed when it goes.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd();
  Fd(Fd&& o) noexcept : fd_(o.Release()) {}
  Fd& operator=(Fd&& o) noexcept;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int Release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_ = -1;
};

// The root, opened as a directory (a link to it is followed: the operator
// chose it). IoError / NotFound naming `what` ("the shared artifact root").
Result<Fd> OpenRoot(const std::string& root, std::string_view what);

// The directory rel under dir ("" is dir itself, duplicated). NotFound when
// a component is missing; FailedPrecondition when one is a link or not a
// directory, with which and why.
Result<Fd> OpenDir(const Fd& dir, std::string_view rel);

// What is found at rel under dir, without opening it.
struct Found {
  int64_t size = 0;
  uint64_t links = 0;
};
// A regular file with one link (and of `size` bytes when given) at rel:
// NotFound when it or a directory on the way is missing, FailedPrecondition
// naming what is there instead (a symbolic link, a FIFO, a socket, a device,
// a directory, a file with N links, N bytes instead of the recorded M).
Result<Found> CheckFile(const Fd& dir, std::string_view rel, std::optional<int64_t> size);

// The same check, then the file opened for reading (O_NONBLOCK, O_CLOEXEC)
// and checked again through its descriptor.
struct Opened {
  Fd fd;
  int64_t size = 0;
};
Result<Opened> OpenFile(const Fd& dir, std::string_view rel, std::optional<int64_t> size);

// The names in a directory (no "." or ".."); IoError when it cannot be read.
Result<std::vector<std::string>> List(const Fd& dir);

// Removes the entry `name` of dir and, when it is a directory, everything in
// it, through descriptors: a link is removed, never followed; a directory
// nested deeper than 16 levels is left (with the error). NotFound is not an
// error (nothing to remove).
Status RemoveTree(const Fd& dir, const std::string& name);
// Removes the directory `name` of dir when it is empty (and a directory).
void RemoveIfEmpty(const Fd& dir, const std::string& name);

// The SHA-256 and size of what an open file holds from its start, read in
// 1 MiB steps; Cancelled when `stop` turns true or the clock passes
// deadline_ms (steady milliseconds, 0 = none) between two steps, IoError
// when a read fails.
struct Digest {
  std::string sha256;
  int64_t size = 0;
};
Result<Digest> HashFile(const Fd& file, const std::atomic<bool>* stop, int64_t deadline_ms);
// Milliseconds of the steady clock (for HashFile's deadline).
int64_t SteadyMs();

}  // namespace kickoff::rooted

#endif  // KICKOFF_CORE_ROOTED_FS_H_
