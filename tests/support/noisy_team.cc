// noisy-team: a test team that never plays (issue 19). It writes what a
// careless team binary may write, to stdout and stderr: random bytes, bytes
// that are not UTF-8 (Latin-1, stray continuation bytes, a character cut in
// half), and a line of 1 MiB without a newline. Then it fails as --fail says:
//   exit    exit code 3
//   segv    SIGSEGV
//   abort   SIGABRT
//   hang    sleeps until it is killed (it never connects)
//   flood   16 MiB more to stdout, then exit code 1
//   close   closes stdout and stderr, then exit code 4
// Other arguments (the team's placeholders) are ignored.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

namespace {

void Noise(FILE* out, unsigned seed) {
  std::mt19937 rng(seed);
  std::string bytes(4096, '\0');
  for (char& c : bytes) {
    c = static_cast<char>(rng() & 0xff);
  }
  std::fwrite(bytes.data(), 1, bytes.size(), out);
  std::fputs("\ncaf\xe9 \x80\xbf stray, cut: \xe2\x82\n", out);
  const std::string line(1 << 20, 'x');
  std::fwrite(line.data(), 1, line.size(), out);
  std::fputs("\xc3", out);  // the first half of a two-byte character, then the end
  std::fflush(out);
}

}  // namespace

int main(int argc, char** argv) {
  std::string mode = "exit";
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--fail") == 0) {
      mode = argv[i + 1];
    }
  }
  Noise(stdout, 1);
  Noise(stderr, 2);
  if (mode == "segv") {
    std::raise(SIGSEGV);
  } else if (mode == "abort") {
    std::abort();
  } else if (mode == "hang") {
    while (true) {
      ::pause();
    }
  } else if (mode == "flood") {
    const std::string chunk(1 << 16, '\xff');
    for (int i = 0; i < 256; ++i) {
      std::fwrite(chunk.data(), 1, chunk.size(), stdout);
    }
    return 1;
  } else if (mode == "close") {
    std::fclose(stdout);
    std::fclose(stderr);
    return 4;
  }
  return 3;
}
