#include "analysis/line_reader.h"

#include <zlib.h>

#include <cerrno>
#include <cstring>

namespace kickoff::analysis {

Result<std::unique_ptr<LineReader>> LineReader::Open(const std::string& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) {
    return errno == ENOENT ? Status::NotFound(path + ": no such file")
                           : Status::IoError(path + ": " + std::strerror(errno));
  }
  gzbuffer(f, 1 << 17);
  return std::unique_ptr<LineReader>(new LineReader(f));
}

LineReader::~LineReader() { gzclose(static_cast<gzFile>(file_)); }

bool LineReader::Next(std::string* line, bool* complete) {
  gzFile f = static_cast<gzFile>(file_);
  line->clear();
  bool got = false;
  while (gzgets(f, buf_.data(), static_cast<int>(buf_.size())) != nullptr) {
    got = true;
    line->append(buf_.data());
    if (!line->empty() && line->back() == '\n') {
      break;
    }
  }
  if (!got) {
    int err = 0;
    gzerror(f, &err);
    cut_short_ = err != Z_OK && err != Z_STREAM_END && number_ > 0;
    return false;
  }
  ++number_;
  *complete = !line->empty() && line->back() == '\n';
  while (!line->empty() && (line->back() == '\n' || line->back() == '\r')) {
    line->pop_back();
  }
  return true;
}

}  // namespace kickoff::analysis
