// The files of a match's run directory, as the runner reads and writes them:
// the ends of the processes' outputs, the server's logs (renamed at its exit,
// or still incomplete.*), the CSV line, and the programs that ran.
#ifndef KICKOFF_WORKER_RUN_FILES_H_
#define KICKOFF_WORKER_RUN_FILES_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace kickoff::worker {

// The last max_bytes of a file ("" when it cannot be read).
std::string ReadTail(const std::string& path, size_t max_bytes = 1 << 20);

// The size of a file, -1 when it is not there.
int64_t FileSize(const std::string& path);

// The game (ext ".rcg") or text (".rcl") log in dir, gzipped or not: the
// renamed file when there is one, else incomplete.*; "" when neither is.
std::string FindLog(const std::string& dir, const std::string& ext);

// Writes src to dst gzipped (fast level), or copies it when it already is.
Status GzipTo(const std::string& src, const std::string& dst);

// The last CSVSaver row's left and right score (nullopt without one).
std::optional<std::pair<int, int>> CsvScore(const std::string& path);

// The lines of a server's output that give its seeds ("... Seed: N").
std::vector<std::string> SeedLines(const std::string& out);

std::string FirstLine(const std::string& text);

// sha256 of a program, remembered per path, size, modification time and
// inode: the same binaries start every match. Thread-safe.
Result<std::string> ProgramHash(const std::string& path);

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_RUN_FILES_H_
