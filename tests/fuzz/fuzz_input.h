// A fuzz input as a file: the readers take paths (plain or gzip), so each
// input is written to one memfd and read back through /proc/self/fd.
#ifndef KICKOFF_TESTS_FUZZ_FUZZ_INPUT_H_
#define KICKOFF_TESTS_FUZZ_FUZZ_INPUT_H_

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

namespace kickoff::fuzz {

// The path of a file holding exactly data[0, size).
inline std::string AsFile(const uint8_t* data, size_t size) {
  static const int fd = ::memfd_create("kickoff-fuzz", 0);
  if (fd < 0 || ::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) {
    std::abort();
  }
  return "/proc/self/fd/" + std::to_string(fd);
}

}  // namespace kickoff::fuzz

#endif  // KICKOFF_TESTS_FUZZ_FUZZ_INPUT_H_
