// kickoffd's request handling past authentication, with JSON-shaped bodies:
// an input is "METHOD TARGET\nBODY"; it is sent as one well-formed HTTP/1.1
// request with the valid token and the body's length, to the in-process
// kickoffd of fuzz_daemon.h. The seeds (tests/fuzz/seeds/api) submit a
// batch, lease its tasks and complete them; the dictionary (api.dict) holds
// the API's field names and values. Every request must be answered.
#include <cstdint>
#include <string>
#include <string_view>

#include "tests/fuzz/fuzz_daemon.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  kickoff::fuzz::StartFuzzDaemon();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  const size_t nl = in.find('\n');
  std::string_view line = in.substr(0, nl);
  const std::string_view body =
      nl == std::string_view::npos ? std::string_view() : in.substr(nl + 1);
  // The request line must stay one line of printable bytes, or this would
  // fuzz HTTP framing again (http_request does that).
  for (char c : line) {
    if (static_cast<unsigned char>(c) < 0x21 && c != ' ') {
      return -1;
    }
  }
  const size_t sp = line.find(' ');
  if (sp == std::string_view::npos || sp == 0 || sp + 1 >= line.size()) {
    return -1;
  }
  std::string request(line);
  request +=
      " HTTP/1.1\r\nHost: kickoffd\r\nAuthorization: Bearer fuzz-token\r\n"
      "Content-Type: application/json\r\nConnection: close\r\nContent-Length: ";
  request += std::to_string(body.size());
  request += "\r\n\r\n";
  request += body;
  kickoff::fuzz::SendConnection(reinterpret_cast<const uint8_t*>(request.data()), request.size());
  return 0;
}
