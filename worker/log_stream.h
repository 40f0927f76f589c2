// LogStream: compresses a log while the server is still writing it, and
// hands its complete lines to an RcgHandler, so that when the server exits
// only the last few kilobytes are left to read, compress and parse.
//
// The server writes `incomplete.rcg` (or `.rcl`) and renames it at the end;
// the stream keeps the file open, so it reads the same file under its new
// name. Finish() checks that the renamed log is that file and has been read
// to its end; when it is not (another name scheme, a file the server wrote
// compressed), the caller falls back to compressing and reading the final
// log after the match. Not thread-safe; one per log.
#ifndef KICKOFF_WORKER_LOG_STREAM_H_
#define KICKOFF_WORKER_LOG_STREAM_H_

#include <cstdint>
#include <cstdio>
#include <string>

#include "analysis/rcg_reader.h"
#include "core/status.h"

namespace kickoff::worker {

class LogStream {
 public:
  // running: the path the server writes to; gz: the compressed copy to make;
  // lines: parses the log as a game log when not null.
  LogStream(std::string running, std::string gz, analysis::RcgHandler* lines);
  ~LogStream();
  LogStream(const LogStream&) = delete;
  LogStream& operator=(const LogStream&) = delete;

  // Reads and compresses what was written since the last call (opens the
  // running file once it exists). Errors stop the stream (see ok()).
  void Pump();
  // After the server exited: reads the rest and closes the compressed copy.
  // Ok when final_path is the file that was streamed and all of it is in the
  // copy (and, with a handler, every line was handed over); otherwise the
  // copy is removed, so that the caller can write the file itself.
  Status Finish(const std::string& final_path);

  bool started() const { return in_ != nullptr; }
  bool ok() const { return error_.empty(); }
  int64_t bytes() const { return bytes_; }

 private:
  Status Check(const std::string& final_path);
  void Lines(const char* data, size_t n);
  void Line(std::string_view line);

  std::string running_, gz_;
  analysis::RcgHandler* lines_;
  std::FILE* in_ = nullptr;
  void* out_ = nullptr;  // gzFile
  int64_t bytes_ = 0;
  std::string error_;
  // Line splitting for the handler.
  std::string carry_;
  int64_t line_no_ = 0;
  int version_ = 0;
  bool text_log_ = true;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_LOG_STREAM_H_
