// kickoffd's request handling: a real HttpServer and Coordinator (SQLite in
// a temporary directory) on loopback, in this process, so that the
// sanitizers watch them. Each input is sent as the bytes of one connection,
// which is then half-closed; the server must answer or close within 5 s.
// The token is "fuzz-token", so that inputs can get past authentication.
#include <cstdint>

#include "tests/fuzz/fuzz_daemon.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  kickoff::fuzz::StartFuzzDaemon();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  kickoff::fuzz::SendConnection(data, size);
  return 0;
}
