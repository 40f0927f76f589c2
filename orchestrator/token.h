// The bearer token of a kickoffd: read from a file, or created (32 random
// bytes as hex, mode 0600) in the data directory when none is given.
#ifndef KICKOFF_ORCHESTRATOR_TOKEN_H_
#define KICKOFF_ORCHESTRATOR_TOKEN_H_

#include <cstddef>
#include <string>

#include "core/status.h"

namespace kickoff::orchestrator {

// A server's token: ReadTokenFile (core/token_file.h), refusing (InvalidArgument, saying how to fix
// it) a file that its group or others can read, as ssh does with a private
// key, and a token shorter than kMinTokenBytes.
inline constexpr size_t kMinTokenBytes = 16;
Result<std::string> ReadServerToken(const std::string& path);
// ReadServerToken, creating path with a fresh token (mode 0600) when it does
// not exist.
Result<std::string> ReadOrCreateToken(const std::string& path);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_TOKEN_H_
