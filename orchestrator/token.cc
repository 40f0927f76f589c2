#include "orchestrator/token.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

namespace kickoff::orchestrator {

Result<std::string> ReadToken(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return Status::NotFound(path + ": cannot read the token file");
  }
  std::string line;
  std::getline(in, line);
  size_t a = line.find_first_not_of(" \t\r\n");
  size_t b = line.find_last_not_of(" \t\r\n");
  if (a == std::string::npos) {
    return Status::InvalidArgument(path + ": the token file is empty");
  }
  return line.substr(a, b - a + 1);
}

Result<std::string> ReadOrCreateToken(const std::string& path) {
  if (::access(path.c_str(), F_OK) == 0) {
    return ReadToken(path);
  }
  std::random_device rd;
  static const char* kHex = "0123456789abcdef";
  std::string token;
  for (int i = 0; i < 32; ++i) {
    unsigned v = rd() & 0xff;
    token += kHex[v >> 4];
    token += kHex[v & 0xf];
  }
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
