#include "worker/growing_upload.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "core/messages.h"

namespace kickoff::worker {

GrowingUpload::GrowingUpload(std::string path, client::routes::ArtifactPut where, int64_t min_part)
    : path_(std::move(path)), where_(std::move(where)), min_part_(min_part) {
  where_.size.reset();
  where_.sha256.reset();
  where_.partial = true;
}

void GrowingUpload::Stop(std::string why) {
  broken_ = true;
  why_ = std::move(why);
}

bool GrowingUpload::HashRange(int64_t from, int64_t to) {
  std::FILE* in = std::fopen(path_.c_str(), "rb");
  if (in == nullptr) {
    return false;
  }
  std::vector<char> chunk(1 << 16);
  bool ok = std::fseek(in, static_cast<long>(from), SEEK_SET) == 0;
  for (int64_t at = from; ok && at < to;) {
    const size_t n = std::fread(chunk.data(), 1, std::min<int64_t>(chunk.size(), to - at), in);
    ok = n > 0;
    hash_->Update(std::string_view(chunk.data(), n));
    at += static_cast<int64_t>(n);
  }
  std::fclose(in);
  return ok;
}

void GrowingUpload::SendPart(client::CoordinatorApi& api) {
  struct stat st {};
  if (broken_ || ::stat(path_.c_str(), &st) != 0) {
    return;  // stopped, or not written yet
  }
  if (parts_ > 0 && (st.st_ino != inode_ || st.st_dev != device_)) {
    Stop(path_ + " was replaced");
    return;
  }
  const int64_t size = st.st_size;
  if (size < sent_) {
    Stop(path_ + " shrank");
    return;
  }
  if (size - sent_ < min_part_) {
    return;
  }
  inode_ = st.st_ino;
  device_ = st.st_dev;
  where_.offset = sent_;
  Result<msg::PartReceived> got = api.UploadPart(where_, path_, static_cast<uint64_t>(size));
  if (!got.ok()) {
    // A link that failed may come back: the next part starts again where the
    // last one that arrived ended. Anything else ends the parts.
    if (got.status().code() == StatusCode::kUnavailable && ++failures_ < kMaxFailures) {
      return;
    }
    Stop(got.status().code() == StatusCode::kUnavailable
             ? "kickoffd could not be reached for " + std::to_string(kMaxFailures) +
                   " parts in a row: " + got.status().message()
             : "a part was refused: " + got.status().message());
    return;
  }
  if (got->received != size) {
    Stop("kickoffd holds " + std::to_string(got->received) + " bytes, not " + std::to_string(size));
    return;
  }
  // Hashed once it arrived (from the page cache): a part cut off leaves the
  // hash as it was.
  if (!HashRange(sent_, size)) {
    Stop(path_ + ": cannot read what was sent");
    return;
  }
  sent_ = size;
  ++parts_;
  failures_ = 0;
}

std::optional<FileDigest> GrowingUpload::Finish() {
  if (broken_ || parts_ == 0) {
    return std::nullopt;
  }
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0 || st.st_ino != inode_ || st.st_dev != device_ ||
      st.st_size < sent_) {
    Stop(path_ + " is not the file the parts came from");
    return std::nullopt;
  }
  // The file is complete: its end is what the parts did not send.
  if (!HashRange(sent_, st.st_size)) {
    Stop(path_ + ": cannot read its end");
    return std::nullopt;
  }
  broken_ = true;  // the hash is spent
  return FileDigest{hash_->HexDigest(), static_cast<int64_t>(st.st_size)};
}

}  // namespace kickoff::worker
