#include "client/api_client.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/url/encode.hpp>
#include <boost/url/parse.hpp>
#include <boost/url/rfc/unreserved_chars.hpp>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "core/printable.h"
#include "core/strict_json.h"
#include "core/utf8.h"

namespace kickoff::client {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::ip::tcp;
using nlohmann::json;

// An error reply's detail ({"error", "detail"}), read strictly: else its body.
Status StatusFromReply(const HttpReply& r) {
  std::string detail = r.body;
  const json j = json::parse(r.body, nullptr, false);
  Diagnostics ignored("error reply");
  ObjectReader reader(j, "", ignored);
  reader.String("detail", &detail, false);
  return Status(StatusForHttp(r.status),
                "HTTP " + std::to_string(r.status) + ": " + ValidUtf8(detail));
}

}  // namespace

StatusCode StatusForHttp(int status) {
  if (status >= 200 && status < 300) return StatusCode::kOk;
  switch (status) {
    case 400:
      return StatusCode::kInvalidArgument;
    case 401:
      return StatusCode::kPermissionDenied;
    case 404:
      return StatusCode::kNotFound;
    case 409:
      return StatusCode::kFailedPrecondition;
    case 410:
      return StatusCode::kCancelled;
    case 413:
      return StatusCode::kResourceExhausted;
    case 503:
      return StatusCode::kUnavailable;
    default:
      return status >= 500 ? StatusCode::kInternal : StatusCode::kInvalidArgument;
  }
}

std::string UrlEncode(const std::string& s) {
  return boost::urls::encode(s, boost::urls::unreserved_chars);
}

Result<Endpoint> Endpoint::Parse(const std::string& url) {
  namespace urls = boost::urls;
  auto bad = [&](const std::string& why) {
    return Status::InvalidArgument("coordinator URL '" + Printable(url) + "': " + why);
  };
  // "HOST:PORT" is read as "http://HOST:PORT" (else "localhost:7700" would
  // be a URL of scheme "localhost").
  const std::string text = url.find("://") == std::string::npos ? "http://" + url : url;
  const urls::result<urls::url_view> u = urls::parse_uri(text);
  if (!u) {
    return bad("not a URL (" + u.error().message() + ")");
  }
  if (u->scheme_id() != urls::scheme::http) {
    return bad("only http:// coordinators are supported (this client has no TLS)");
  }
  if (u->has_userinfo()) {
    return bad("a user or password in the URL is not supported (the token is given apart)");
  }
  const urls::string_view path = u->encoded_path();
  if (!path.empty() && path.front() != '/') {
    // Boost.URL 1.81 reads "host:80x" as port "80" and a path "x".
    return bad("bad port '" + std::string(u->port()) + std::string(path) + "' (1 to 65535)");
  }
  if (path != "" && path != "/") {
    return bad("a path is not supported: the API is at the root of the coordinator");
  }
  if (u->has_query() || u->has_fragment()) {
    return bad("a query or fragment is not supported");
  }
  Endpoint e;
  switch (u->host_type()) {
    case urls::host_type::ipv4:
    case urls::host_type::ipv6:
      e.host = u->host_address();  // an IPv6 address without its brackets
      break;
    case urls::host_type::name:
      if (u->encoded_host().find('%') != urls::string_view::npos) {
        return bad("a percent escape in the host name is not supported");
      }
      e.host = u->encoded_host();
      break;
    default:
      break;
  }
  if (e.host.empty()) {
    return bad("no host");
  }
  if (u->has_port()) {
    const urls::string_view digits = u->port();
    int p = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), p);
    if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || p <= 0 ||
        p > 65535) {
      return bad("bad port '" + std::string(digits) + "' (1 to 65535)");
    }
    e.port = static_cast<uint16_t>(p);
  }
  return e;
}

std::string Endpoint::ToString() const {
  const bool ipv6 = host.find(':') != std::string::npos;
  return "http://" + (ipv6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

// Every operation runs asynchronously on the client's own io_context, so
// that the stream's timeout applies to it (Beast's timeouts do not apply to
// synchronous calls): a peer or a link that goes silent fails the call within
// the timeout instead of blocking it for as long as TCP retransmits.
struct ApiClient::Impl {
  asio::io_context io;
  std::unique_ptr<beast::tcp_stream> stream;
  beast::flat_buffer buffer;
  std::chrono::seconds timeout;

  // Starts op(handler) and runs it to its end.
  template <typename Op>
  beast::error_code Run(Op&& op) {
    beast::error_code result = asio::error::would_block;
    op([&result](beast::error_code ec, auto&&...) { result = ec; });
    io.restart();
    io.run();
    return result;
  }

  Status Connect(const Endpoint& e) {
    stream = std::make_unique<beast::tcp_stream>(io);
    beast::error_code ec;
    tcp::resolver resolver(io);
    auto results = resolver.resolve(e.host, std::to_string(e.port), ec);
    if (ec) {
      stream.reset();
      return Status::Unavailable("cannot resolve " + e.host + ": " + ec.message());
    }
    stream->expires_after(timeout);
    ec = Run([&](auto h) { stream->async_connect(results, std::move(h)); });
    if (ec) {
      stream.reset();
      return Status::Unavailable("cannot connect to " + e.ToString() + ": " + ec.message());
    }
    // Requests go out whole as soon as they are written: without this, the
    // last small segment of an upload waits for the peer's delayed ACK (40 ms).
    stream->socket().set_option(tcp::no_delay(true), ec);
    buffer.clear();
    return Status::Ok();
  }

  template <typename Message>
  beast::error_code Write(Message& m) {
    stream->expires_after(timeout);
    return Run([&](auto h) { http::async_write(*stream, m, std::move(h)); });
  }
  beast::error_code WriteBytes(const char* data, size_t n) {
    stream->expires_after(timeout);
    return Run([&](auto h) { asio::async_write(*stream, asio::buffer(data, n), std::move(h)); });
  }
  template <typename Parser>
  beast::error_code ReadHeader(Parser& p) {
    stream->expires_after(timeout);
    return Run([&](auto h) { http::async_read_header(*stream, buffer, p, std::move(h)); });
  }
  // Reads the rest of the message, each read within the timeout.
  template <typename Parser>
  beast::error_code ReadBody(Parser& p) {
    beast::error_code ec;
    while (!ec && !p.is_done()) {
      stream->expires_after(timeout);
      ec = Run([&](auto h) { http::async_read_some(*stream, buffer, p, std::move(h)); });
    }
    return ec;
  }

  // Sends req and reads a string reply; false on a transport error.
  template <typename Request>
  bool Exchange(Request& req, HttpReply* out, beast::error_code* ec) {
    *ec = Write(req);
    if (*ec) {
      return false;
    }
    return ReadReply(out, ec);
  }

  bool ReadReply(HttpReply* out, beast::error_code* ec) {
    http::response_parser<http::string_body> parser;
    parser.body_limit(64 << 20);
    *ec = ReadHeader(parser);
    if (!*ec) {
      *ec = ReadBody(parser);
    }
    if (*ec) {
      return false;
    }
    out->status = static_cast<int>(parser.get().result_int());
    out->body = std::move(parser.get().body());
    if (!parser.get().keep_alive()) {
      stream.reset();
    }
    return true;
  }
};

ApiClient::ApiClient(Endpoint endpoint)
    : endpoint_(std::move(endpoint)), impl_(std::make_unique<Impl>()) {
  impl_->timeout = endpoint_.timeout;
}

ApiClient::~ApiClient() = default;

Result<HttpReply> ApiClient::Raw(const std::string& method, const std::string& target,
                                 const std::string& body, bool with_token) {
  http::request<http::string_body> req{http::string_to_verb(method), target, 11};
  req.set(http::field::host, endpoint_.host);
  req.set(http::field::user_agent, "kickoff");
  if (with_token) {
    req.set(http::field::authorization, "Bearer " + endpoint_.token);
  }
  if (!body.empty()) {
    req.set(http::field::content_type, "application/json");
  }
  req.body() = body;
  req.prepare_payload();
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!impl_->stream) {
      KICKOFF_RETURN_IF_ERROR(impl_->Connect(endpoint_));
    }
    HttpReply reply;
    beast::error_code ec;
    if (impl_->Exchange(req, &reply, &ec)) {
      return reply;
    }
    impl_->stream.reset();  // a dropped keep-alive connection: once more on a new one
    if (attempt == 1) {
      return Status::Unavailable(method + " " + endpoint_.ToString() + target + ": " +
                                 ec.message());
    }
  }
  return Status::Unavailable("unreachable");
}

Result<json> ApiClient::Call(const std::string& method, const std::string& target,
                             const std::optional<json>& body) {
  KICKOFF_ASSIGN_OR_RETURN(HttpReply r,
                           Raw(method, target, body ? DumpJson(*body) : std::string()));
  if (r.status < 200 || r.status >= 300) {
    return StatusFromReply(r);
  }
  if (r.body.empty()) {
    return json::object();
  }
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded()) {
    return Status::Internal(method + " " + target + ": the reply is not JSON");
  }
  return j;
}

Result<json> ApiClient::Upload(const std::string& target, const std::string& path, uint64_t offset,
                               std::optional<uint64_t> end) {
  // The header through Beast, then the file in large chunks straight to the
  // socket (Beast's file body moves 4 KiB at a time). Every chunk, and the
  // reply, has the client's timeout: a link that stops carrying data fails
  // the upload within it, however large the file.
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (in == nullptr) {
    return Status::NotFound(path + ": " + std::strerror(errno));
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> closer(in, &std::fclose);
  std::error_code fec;
  const uint64_t file_size = std::filesystem::file_size(path, fec);
  if (fec) {
    return Status::NotFound(path + ": " + fec.message());
  }
  if (end && *end > file_size) {
    return Status::InvalidArgument(path + ": has " + std::to_string(file_size) + " bytes, not " +
                                   std::to_string(*end));
  }
  const uint64_t size = end.value_or(file_size);
  if (offset > size || std::fseek(in, static_cast<long>(offset), SEEK_SET) != 0) {
    return Status::InvalidArgument(path + ": cannot start at byte " + std::to_string(offset) +
                                   " of " + std::to_string(size));
  }
  http::request<http::empty_body> req{http::verb::put, target, 11};
  req.set(http::field::host, endpoint_.host);
  req.set(http::field::authorization, "Bearer " + endpoint_.token);
  req.set(http::field::content_type, "application/octet-stream");
  req.content_length(size - offset);
  if (!impl_->stream) {
    KICKOFF_RETURN_IF_ERROR(impl_->Connect(endpoint_));
  }
  http::request_serializer<http::empty_body> sr{req};
  impl_->stream->expires_after(impl_->timeout);
  beast::error_code ec =
      impl_->Run([&](auto h) { http::async_write_header(*impl_->stream, sr, std::move(h)); });
  std::vector<char> chunk(1 << 18);
  uint64_t sent = offset;
  while (!ec && sent < size) {
    const size_t n = std::fread(chunk.data(), 1, std::min<uint64_t>(chunk.size(), size - sent), in);
    if (n == 0) {
      impl_->stream.reset();
      return Status::IoError(path + ": short read after " + std::to_string(sent) + " bytes");
    }
    ec = impl_->WriteBytes(chunk.data(), n);
    sent += n;
  }
  HttpReply reply;
  if (ec || !impl_->ReadReply(&reply, &ec)) {
    impl_->stream.reset();
    return Status::Unavailable("upload to " + target + ": " + ec.message());
  }
  if (reply.status < 200 || reply.status >= 300) {
    return StatusFromReply(reply);
  }
  return json::parse(reply.body, nullptr, false);
}

Status ApiClient::Download(const std::string& target, const std::string& path) {
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, endpoint_.host);
  req.set(http::field::authorization, "Bearer " + endpoint_.token);
  if (!impl_->stream) {
    KICKOFF_RETURN_IF_ERROR(impl_->Connect(endpoint_));
  }
  beast::error_code ec = impl_->Write(req);
  if (ec) {
    impl_->stream.reset();
    return Status::Unavailable("download " + target + ": " + ec.message());
  }
  http::response_parser<http::empty_body> header;
  header.body_limit(boost::none);
  ec = impl_->ReadHeader(header);
  if (ec) {
    impl_->stream.reset();
    return Status::Unavailable("download " + target + ": " + ec.message());
  }
  if (header.get().result_int() != 200) {
    http::response_parser<http::string_body> rest(std::move(header));
    ec = impl_->ReadBody(rest);
    HttpReply r{static_cast<int>(rest.get().result_int()), rest.get().body()};
    impl_->stream.reset();
    return StatusFromReply(r);
  }
  http::response_parser<http::file_body> fp(std::move(header));
  fp.body_limit(boost::none);
  const std::string part = path + ".part";
  fp.get().body().open(part.c_str(), beast::file_mode::write, ec);
  if (ec) {
    impl_->stream.reset();
    return Status::IoError(part + ": " + ec.message());
  }
  ec = impl_->ReadBody(fp);
  fp.get().body().close();
  if (ec) {
    impl_->stream.reset();
    std::filesystem::remove(part);
    return Status::Unavailable("download " + target + ": " + ec.message());
  }
  if (!fp.get().keep_alive()) {
    impl_->stream.reset();
  }
  std::error_code fec;
  std::filesystem::rename(part, path, fec);
  return fec ? Status::IoError(path + ": " + fec.message()) : Status::Ok();
}

}  // namespace kickoff::client
