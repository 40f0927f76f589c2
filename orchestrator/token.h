// The bearer token of a kickoffd: read from a file, or created (32 random
// bytes as hex, mode 0600) in the data directory when none is given.
#ifndef KICKOFF_ORCHESTRATOR_TOKEN_H_
#define KICKOFF_ORCHESTRATOR_TOKEN_H_

#include <string>

#include "core/status.h"

namespace kickoff::orchestrator {

// The first line of path, without surrounding whitespace; InvalidArgument when empty.
Result<std::string> ReadToken(const std::string& path);
// Reads path, creating it with a fresh token (mode 0600) when it does not exist.
Result<std::string> ReadOrCreateToken(const std::string& path);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_TOKEN_H_
