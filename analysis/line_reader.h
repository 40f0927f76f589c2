// LineReader: the lines of a log file, plain or gzip-compressed (zlib reads
// both), one at a time so that memory stays flat however long the log is.
// Shared by the rcg and rcl readers. Not thread-safe; one per file.
#ifndef KICKOFF_ANALYSIS_LINE_READER_H_
#define KICKOFF_ANALYSIS_LINE_READER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/status.h"

namespace kickoff::analysis {

class LineReader {
 public:
  // NotFound / IoError naming the path.
  static Result<std::unique_ptr<LineReader>> Open(const std::string& path);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // The next line without its line ending; false at the end of the file.
  // *complete is false for a last line without a newline (a cut file).
  bool Next(std::string* line, bool* complete);
  // 1-based number of the line Next() returned last.
  int64_t line_number() const { return number_; }
  // After Next() returned false: the compressed stream ended early.
  bool cut_short() const { return cut_short_; }

 private:
  explicit LineReader(void* file) : file_(file), buf_(1 << 16) {}

  void* file_;  // gzFile
  std::vector<char> buf_;
  int64_t number_ = 0;
  bool cut_short_ = false;
};

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_LINE_READER_H_
