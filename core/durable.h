// Durability on disk: a file's bytes, or a directory's entries, forced to
// stable storage (fsync(2)), so that a row committed after the call never
// names a file a power cut can lose. IoError naming the path when the OS
// refuses. Links are not followed.
#ifndef KICKOFF_CORE_DURABLE_H_
#define KICKOFF_CORE_DURABLE_H_

#include <string>

#include "core/status.h"

namespace kickoff {

// fsync of the regular file at path.
Status SyncFile(const std::string& path);
// fsync of the directory at path (its entries: a file created, renamed or
// removed in it).
Status SyncDir(const std::string& path);

}  // namespace kickoff

#endif  // KICKOFF_CORE_DURABLE_H_
