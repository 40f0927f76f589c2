// A bearer token file, as kickoffd, kickoff-worker and the CLI read it: the
// first line, without surrounding whitespace.
#ifndef KICKOFF_CORE_TOKEN_FILE_H_
#define KICKOFF_CORE_TOKEN_FILE_H_

#include <string>

#include "core/status.h"

namespace kickoff {

// NotFound when path cannot be read; InvalidArgument when its first line is empty.
Result<std::string> ReadTokenFile(const std::string& path);

}  // namespace kickoff

#endif  // KICKOFF_CORE_TOKEN_FILE_H_
