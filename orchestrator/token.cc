#include "orchestrator/token.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/secret.h"
#include "core/token_file.h"

namespace kickoff::orchestrator {

Result<std::string> ReadServerToken(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return Status::NotFound(path + ": cannot read the token file: " + std::strerror(errno));
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return Status::InvalidArgument(path + ": the token file can be read by others (mode " + mode +
                                   "); make it the owner's alone: chmod 600 " + path);
  }
  KICKOFF_ASSIGN_OR_RETURN(std::string token, ReadTokenFile(path));
  if (token.size() < kMinTokenBytes) {
    return Status::InvalidArgument(path + ": the token is " + std::to_string(token.size()) +
                                   " bytes, fewer than " + std::to_string(kMinTokenBytes) +
                                   "; write a longer one, e.g. openssl rand -hex 32 > " + path);
  }
  return token;
}

Result<std::string> ReadOrCreateToken(const std::string& path) {
  if (::access(path.c_str(), F_OK) == 0) {
    return ReadServerToken(path);
  }
  const std::string token = RandomHex(32);
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) {
    return Status::IoError(path + ": " + std::strerror(errno));
  }
  std::string line = token + "\n";
  bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::fchmod(fd, 0600);
  ::close(fd);
  if (!ok) {
    return Status::IoError(path + ": cannot write the token");
  }
  return token;
}

}  // namespace kickoff::orchestrator
