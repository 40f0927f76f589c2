#include "worker/port_allocator.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace kickoff::worker {
namespace {

// Binds UDP port on all interfaces, as rcssserver will; -1 when taken.
int Probe(int port) {
  int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return -1;
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

PortBlock::PortBlock(int base, int lock_fd, std::array<int, 3> probes)
    : base_(base), lock_fd_(lock_fd), probes_(probes) {}

PortBlock::~PortBlock() {
  ReleaseProbes();
  if (lock_fd_ >= 0) {
    ::flock(lock_fd_, LOCK_UN);
    ::close(lock_fd_);
  }
}

void PortBlock::ReleaseProbes() {
  for (int& fd : probes_) {
    if (fd >= 0) {
      ::close(fd);
      fd = -1;
    }
  }
}

PortAllocator::PortAllocator(int first, int end, std::string lock_dir)
    : first_(first), end_(end), next_(first), lock_dir_(std::move(lock_dir)) {}

std::string PortAllocator::DefaultLockDir() {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/kickoff-ports";
}

Result<std::unique_ptr<PortBlock>> PortAllocator::Acquire(const std::set<int>& avoid) {
  std::lock_guard<std::mutex> lock(mu_);
  std::error_code ec;
  std::filesystem::create_directories(lock_dir_, ec);
  ::chmod(lock_dir_.c_str(), 01777);  // shared by the workers of every user of the host
  const int blocks = (end_ - first_) / 3;
  for (int i = 0; i < blocks; ++i) {
    const int base = next_;
    next_ += 3;
    if (next_ + 2 >= end_) {
      next_ = first_;
    }
    if (avoid.count(base) != 0) {
      continue;
    }
    std::string path = lock_dir_ + "/kickoff-udp-" + std::to_string(base) + ".lock";
    int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) {
      return Status::IoError(path + ": " + std::strerror(errno));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      continue;  // another worker's match
    }
    std::array<int, 3> probes{Probe(base), Probe(base + 1), Probe(base + 2)};
    if (probes[0] < 0 || probes[1] < 0 || probes[2] < 0) {
      for (int p : probes) {
        if (p >= 0) {
          ::close(p);
        }
      }
      ::flock(fd, LOCK_UN);
      ::close(fd);
      continue;  // some other program holds a port of the block
    }
    return std::make_unique<PortBlock>(base, fd, probes);
  }
  return Status::ResourceExhausted("no free UDP port block in " + std::to_string(first_) + "-" +
                                   std::to_string(end_ - 1));
}

}  // namespace kickoff::worker
