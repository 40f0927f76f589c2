#include "core/durable.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace kickoff {
namespace {

Status SyncOpened(const std::string& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), flags | O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    return Status::IoError(std::string("cannot open ") + what + " " + path +
                           " to sync it: " + std::strerror(errno));
  }
  int rc;
  do {
    rc = ::fsync(fd);
  } while (rc != 0 && errno == EINTR);
  const int err = errno;
  ::close(fd);
  if (rc != 0) {
    return Status::IoError(std::string("fsync of ") + what + " " + path + ": " +
                           std::strerror(err));
  }
  return Status::Ok();
}

}  // namespace

Status SyncFile(const std::string& path) { return SyncOpened(path, 0, "file"); }

Status SyncDir(const std::string& path) { return SyncOpened(path, O_DIRECTORY, "directory"); }

}  // namespace kickoff
