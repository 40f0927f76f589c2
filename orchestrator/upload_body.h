// HashingFileBody: a Beast body that stores an upload in a file and hashes it
// on arrival, so that checking the declared size and sha256 costs no second
// read of the file. Only for parsing requests (kickoffd never sends one).
#ifndef KICKOFF_ORCHESTRATOR_UPLOAD_BODY_H_
#define KICKOFF_ORCHESTRATOR_UPLOAD_BODY_H_

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/buffer.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/optional.hpp>
#include <cerrno>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "core/sha256.h"

namespace kickoff::orchestrator {

struct HashingFileBody {
  class value_type {
   public:
    value_type() = default;
    value_type(value_type&& o) noexcept
        : fd_(o.fd_),
          owner_(std::move(o.owner_)),
          hash_(std::move(o.hash_)),
          bytes_(o.bytes_),
          reread_(o.reread_) {
      o.fd_ = -1;
    }
    value_type& operator=(value_type&& o) noexcept {
      if (this != &o) {
        Close();
        fd_ = o.fd_;
        owner_ = std::move(o.owner_);
        hash_ = std::move(o.hash_);
        bytes_ = o.bytes_;
        reread_ = o.reread_;
        o.fd_ = -1;
      }
      return *this;
    }
    ~value_type() { Close(); }

    // Creates (or truncates) path, 0600. With offset > 0 the body resumes
    // an upload: the file is cut to its first `offset` bytes and the body
    // is appended to them. Those bytes are hashed again, unless `prefix` is
    // their hash (kept from the request that wrote them). `owner` is asked
    // before every write; when it says no, the write fails with ECANCELED.
    std::error_code Open(const std::string& path, int64_t offset = 0,
                         std::function<bool()> owner = {},
                         std::shared_ptr<Sha256> prefix = nullptr) {
      Close();
      const bool hashed = offset > 0 && prefix != nullptr;
      hash_ = hashed ? std::move(prefix) : std::make_shared<Sha256>();
      bytes_ = hashed ? offset : 0;
      reread_ = 0;
      owner_ = std::move(owner);
      fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | (offset > 0 ? 0 : O_TRUNC) | O_CLOEXEC, 0600);
      if (fd_ < 0) {
        return {errno, std::generic_category()};
      }
      if (offset > 0) {
        if (::ftruncate(fd_, offset) != 0 || ::lseek(fd_, offset, SEEK_SET) != offset) {
          return {errno, std::generic_category()};
        }
        std::vector<char> chunk(hashed ? 0 : 1 << 16);
        while (bytes_ < offset) {
          const ssize_t n =
              ::pread(fd_, chunk.data(), std::min<size_t>(chunk.size(), offset - bytes_), bytes_);
          if (n < 0 && errno == EINTR) {
            continue;
          }
          if (n <= 0) {
            return {n < 0 ? errno : EIO, std::generic_category()};
          }
          hash_->Update(std::string_view(chunk.data(), static_cast<size_t>(n)));
          bytes_ += n;
          reread_ += n;
        }
      }
      return {};
    }
    // Closes the file; false when the last writes could not be flushed.
    bool Close() {
      if (fd_ < 0) {
        return true;
      }
      const bool ok = ::close(fd_) == 0;
      fd_ = -1;
      return ok;
    }
    // What has arrived so far; call once, after the body is complete.
    FileDigest Digest() { return {hash_ ? hash_->HexDigest() : Sha256Hex(""), bytes_}; }
    // Instead of Digest(): the hash of the file so far, for a later request
    // that appends to it.
    std::shared_ptr<Sha256> TakeHash() { return std::move(hash_); }
    int64_t bytes() const { return bytes_; }
    // Bytes of the file before the offset that Open() had to hash again.
    int64_t reread() const { return reread_; }

    std::error_code Write(const char* data, size_t n) {
      if (owner_ && !owner_()) {
        return {ECANCELED, std::generic_category()};
      }
      hash_->Update(std::string_view(data, n));
      while (n > 0) {
        const ssize_t w = ::write(fd_, data, n);
        if (w < 0) {
          if (errno == EINTR) {
            continue;
          }
          return {errno, std::generic_category()};
        }
        data += w;
        n -= static_cast<size_t>(w);
        bytes_ += w;
      }
      return {};
    }
    bool is_open() const { return fd_ >= 0; }

   private:
    int fd_ = -1;
    std::function<bool()> owner_;
    std::shared_ptr<Sha256> hash_;
    int64_t bytes_ = 0;
    int64_t reread_ = 0;
  };

  class reader {
   public:
    template <bool isRequest, class Fields>
    reader(boost::beast::http::header<isRequest, Fields>&, value_type& body) : body_(body) {}

    void init(const boost::optional<std::uint64_t>&, boost::beast::error_code& ec) {
      ec = body_.is_open() ? boost::beast::error_code{}
                           : boost::beast::error_code(EBADF, boost::beast::generic_category());
    }
    template <class ConstBufferSequence>
    std::size_t put(const ConstBufferSequence& buffers, boost::beast::error_code& ec) {
      std::size_t n = 0;
      for (auto it = boost::asio::buffer_sequence_begin(buffers);
           it != boost::asio::buffer_sequence_end(buffers); ++it) {
        boost::asio::const_buffer b = *it;
        if (std::error_code e = body_.Write(static_cast<const char*>(b.data()), b.size())) {
          ec.assign(e.value(), boost::beast::generic_category());
          return n;
        }
        n += b.size();
      }
      ec = {};
      return n;
    }
    void finish(boost::beast::error_code& ec) { ec = {}; }

   private:
    value_type& body_;
  };
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_UPLOAD_BODY_H_
