#include "core/token_file.h"

#include <fstream>

namespace kickoff {

Result<std::string> ReadTokenFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return Status::NotFound(path + ": cannot read the token file");
  }
  std::string line;
  std::getline(in, line);
  const size_t a = line.find_first_not_of(" \t\r\n");
  const size_t b = line.find_last_not_of(" \t\r\n");
  if (a == std::string::npos) {
    return Status::InvalidArgument(path + ": the token file is empty");
  }
  return line.substr(a, b - a + 1);
}

}  // namespace kickoff
