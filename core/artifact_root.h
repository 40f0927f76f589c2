// The shared artifact root: a directory on the cluster's shared filesystem
// that kickoffd and its workers both mount (--artifact-root DIR on each).
// A worker writes an attempt's artifacts there instead of uploading them,
// and completes with their paths; kickoffd records them where they are, and
// downloads and extract tasks read them in place.
//
//   DIR/.kickoff-root                   the root's id, written by kickoffd at its first start
//                                       with it; a worker compares it with the one kickoffd
//                                       reports (GET /v1/health) before it writes anything
//   DIR/b<batch>/t<task>/<attempt>/NAME an attempt's artifact (NAME.part while written)
//
// The layout is what makes cleanup possible without a listing in the
// database: an attempt's directory goes when the attempt can no longer
// complete, by the rules of staged uploads (orchestrator/shared_root.h).
#ifndef KICKOFF_CORE_ARTIFACT_ROOT_H_
#define KICKOFF_CORE_ARTIFACT_ROOT_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/status.h"

namespace kickoff::artifact_root {

inline constexpr std::string_view kIdFile = ".kickoff-root";

// "b<batch>/t<task>/<attempt>", relative to the root.
std::string AttemptDir(int64_t batch, int64_t task, std::string_view attempt_id);
// "b<batch>/t<task>/<attempt>/<name>".
std::string PathOf(int64_t batch, int64_t task, std::string_view attempt_id, std::string_view name);

// The parts of a path of the layout; nullopt when it is not one (a name or
// attempt that is not a safe file name, a component that is not "b<n>" or
// "t<n>", anything more or less).
struct Parsed {
  int64_t batch = 0;
  int64_t task = 0;
  std::string attempt_id;
  std::string name;
};
std::optional<Parsed> Parse(std::string_view path);
// "b<n>" or "t<n>" (prefix 'b' or 't').
std::string NumberedName(char prefix, int64_t n);
// "b<n>" or "t<n>" read back; nullopt for anything else.
std::optional<int64_t> NumberedDir(std::string_view component, char prefix);

// DIR/.kickoff-root's id: NotFound when DIR has none, IoError when it
// cannot be read, InvalidArgument when it is not an id.
Result<std::string> ReadId(const std::string& dir);
// kickoffd's side: the id, written (atomically) when DIR has none; DIR is
// made when missing.
Result<std::string> OpenOrCreate(const std::string& dir);

}  // namespace kickoff::artifact_root

#endif  // KICKOFF_CORE_ARTIFACT_ROOT_H_
