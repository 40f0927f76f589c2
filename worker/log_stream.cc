#include "worker/log_stream.h"

#include <sys/stat.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>

namespace kickoff::worker {

LogStream::LogStream(std::string running, std::string gz, analysis::RcgHandler* lines)
    : running_(std::move(running)), gz_(std::move(gz)), lines_(lines) {}

LogStream::~LogStream() {
  if (in_ != nullptr) {
    std::fclose(in_);
  }
  if (out_ != nullptr) {
    gzclose(static_cast<gzFile>(out_));
  }
}

void LogStream::Pump() {
  if (!error_.empty()) {
    return;
  }
  if (in_ == nullptr) {
    in_ = std::fopen(running_.c_str(), "rb");
    if (in_ == nullptr) {
      return;  // not there yet
    }
    out_ = gzopen(gz_.c_str(), "wb1");  // fast: the end of it is on the path to the result
    if (out_ == nullptr) {
      error_ = gz_ + ": cannot create";
      return;
    }
  }
  char buf[1 << 16];
  while (true) {
    size_t n = std::fread(buf, 1, sizeof buf, in_);
    if (n == 0) {
      std::clearerr(in_);  // at the end for now; the server writes on
      return;
    }
    if (gzwrite(static_cast<gzFile>(out_), buf, static_cast<unsigned>(n)) != static_cast<int>(n)) {
      error_ = gz_ + ": write failed (disk full?)";
      return;
    }
    bytes_ += static_cast<int64_t>(n);
    if (lines_ != nullptr) {
      Lines(buf, n);
    }
  }
}

void LogStream::Lines(const char* data, size_t n) {
  size_t start = 0;
  for (size_t i = 0; i < n; ++i) {
    if (data[i] != '\n') {
      continue;
    }
    if (carry_.empty()) {
      Line(std::string_view(data + start, i - start));
    } else {
      carry_.append(data + start, i - start);
      Line(carry_);
      carry_.clear();
    }
    start = i + 1;
  }
  carry_.append(data + start, n - start);
}

void LogStream::Line(std::string_view line) {
  ++line_no_;
  if (!line.empty() && line.back() == '\r') {
    line.remove_suffix(1);
  }
  if (!text_log_) {
    return;
  }
  if (line_no_ == 1) {
    if (line.size() == 4 && line.substr(0, 3) == "ULG" && line[3] >= '4' && line[3] <= '6') {
      version_ = line[3] - '0';
      lines_->OnHeader(version_);
    } else {
      text_log_ = false;  // not a text game log: the caller reads the final file itself
    }
    return;
  }
  std::string what;
  if (!analysis::ParseRcgLine(line, version_, *lines_, &what)) {
    lines_->OnDamage(line_no_, what);
  }
}

Status LogStream::Finish(const std::string& final_path) {
  Status st = Check(final_path);
  if (in_ != nullptr) {
    std::fclose(in_);
    in_ = nullptr;
  }
  if (out_ != nullptr) {
    const int rc = gzclose(static_cast<gzFile>(out_));
    out_ = nullptr;
    if (st.ok() && rc != Z_OK) {
      st = Status::IoError(gz_ + ": write failed (disk full?)");
    }
  }
  if (!st.ok()) {
    std::remove(gz_.c_str());  // the caller compresses the finished log itself
  }
  return st;
}

Status LogStream::Check(const std::string& final_path) {
  Pump();
  if (!error_.empty()) {
    return Status::IoError(error_);
  }
  if (in_ == nullptr) {
    return Status::NotFound(running_ + ": the server never wrote it");
  }
  struct stat streamed {
  }, final_file{};
  if (fstat(fileno(in_), &streamed) != 0 || stat(final_path.c_str(), &final_file) != 0 ||
      streamed.st_ino != final_file.st_ino || streamed.st_dev != final_file.st_dev) {
    return Status::FailedPrecondition(final_path + " is not the file that was streamed");
  }
  if (static_cast<int64_t>(final_file.st_size) != bytes_) {
    return Status::FailedPrecondition(final_path + ": streamed " + std::to_string(bytes_) + " of " +
                                      std::to_string(final_file.st_size) + " bytes");
  }
  if (lines_ != nullptr && !text_log_) {
    return Status::FailedPrecondition(final_path + " is not a text game log");
  }
  if (lines_ != nullptr && !carry_.empty()) {
    // A last line without its newline: a cut log, damaged if it does not parse.
    const std::string last = std::move(carry_);
    carry_.clear();
    ++line_no_;
    std::string what;
    if (text_log_ && !analysis::ParseRcgLine(last, version_, *lines_, &what)) {
      lines_->OnDamage(line_no_, "truncated last line (" + what + ")");
    }
  }
  return Status::Ok();
}

}  // namespace kickoff::worker
