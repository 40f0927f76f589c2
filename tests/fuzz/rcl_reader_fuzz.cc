// The text log reader and the command parser run on every message it finds.
#include <cstdint>

#include "analysis/rcl_reader.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

class Commands : public kickoff::analysis::RclHandler {
 public:
  void OnRecv(const kickoff::analysis::RclRecv& recv) override {
    commands += kickoff::analysis::ParseRclCommands(recv.message).size();
  }
  size_t commands = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = kickoff::fuzz::AsFile(data, size);
  for (bool strict : {false, true}) {
    Commands h;
    (void)kickoff::analysis::ReadRcl(path, h, {strict});
  }
  return 0;
}
