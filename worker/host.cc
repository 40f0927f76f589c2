#include "worker/host.h"

#include <sched.h>
#include <sys/statvfs.h>
#include <unistd.h>

namespace kickoff::worker {

std::vector<int> SlotCpus(const std::vector<int>& allowed, int slots, int slot) {
  const int n = static_cast<int>(allowed.size());
  if (slots <= 1 || n < slots || slot < 0 || slot >= slots) {
    return {};
  }
  return std::vector<int>(allowed.begin() + slot * n / slots,
                          allowed.begin() + (slot + 1) * n / slots);
}

std::string HostName() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) {
    return "";
  }
  return host;
}

int64_t FreeBytes(const std::string& dir) {
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) {
    return -1;
  }
  return static_cast<int64_t>(v.f_bavail) * static_cast<int64_t>(v.f_frsize);
}

std::vector<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> out;
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) {
        out.push_back(c);
      }
    }
  }
  return out;
}

}  // namespace kickoff::worker
