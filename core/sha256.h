// SHA-256 of byte streams and files, as lowercase hex: how artifacts, logs and
// team programs are fingerprinted everywhere in kickoff (OpenSSL's libcrypto).
#ifndef KICKOFF_CORE_SHA256_H_
#define KICKOFF_CORE_SHA256_H_

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "core/status.h"

namespace kickoff {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(std::string_view data);
  // The digest of everything so far, as 64 hex characters. Call once.
  std::string HexDigest();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

std::string Sha256Hex(std::string_view data);

struct FileDigest {
  std::string sha256;
  int64_t size = 0;
};

// Hashes a whole file; NotFound / IoError naming the path.
Result<FileDigest> Sha256File(const std::string& path);

}  // namespace kickoff

#endif  // KICKOFF_CORE_SHA256_H_
