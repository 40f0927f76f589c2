#include "orchestrator/http_server.h"

#include <spdlog/spdlog.h>

#include <boost/beast/core.hpp>
#include <cerrno>
#include <cstdio>
#include <limits>
#include <optional>

#include "core/messages.h"
#include "core/strict_json.h"
#include "core/utf8.h"
#include "orchestrator/http_answer.h"
#include "orchestrator/upload_body.h"

namespace kickoff::orchestrator {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::ip::tcp;
using nlohmann::json;

// What a connection's read buffer may keep between requests.
constexpr size_t kIdleBufferBytes = 16 * 1024;

}  // namespace

HttpServer::HttpServer(asio::io_context& io, Coordinator& coordinator, std::string token,
                       Clock clock, HttpLimits limits, UiAccessOptions ui)
    : io_(io),
      coordinator_(coordinator),
      token_(std::move(token)),
      clock_(std::move(clock)),
      limits_(limits),
      router_(coordinator),
      ui_(ui),
      acceptor_(io),
      reap_timer_(io) {}

Status HttpServer::Listen(const std::string& address, uint16_t port) {
  beast::error_code ec;
  auto addr = asio::ip::make_address(address, ec);
  if (ec) {
    return Status::InvalidArgument("'" + address + "' is not an IP address");
  }
  tcp::endpoint ep(addr, port);
  acceptor_.open(ep.protocol(), ec);
  if (!ec) {
    acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
    acceptor_.bind(ep, ec);
  }
  if (!ec) {
    acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  }
  if (ec) {
    return Status::Unavailable("cannot listen on " + address + ":" + std::to_string(port) + ": " +
                               ec.message());
  }
  port_ = acceptor_.local_endpoint().port();
  return Status::Ok();
}

void HttpServer::SetReader(ReaderFactory open) {
  open_reader_ = std::move(open);
  readers_ = std::make_unique<asio::thread_pool>(2);
}

void HttpServer::Start() {
  asio::co_spawn(io_, AcceptLoop(), asio::detached);
  asio::co_spawn(io_, ReapLoop(), asio::detached);
}

void HttpServer::Stop() {
  stopping_ = true;
  beast::error_code ec;
  acceptor_.close(ec);
  reap_timer_.cancel();
}

asio::awaitable<void> HttpServer::AcceptLoop() {
  while (!stopping_) {
    auto [ec, socket] = co_await acceptor_.async_accept(asio::as_tuple(asio::use_awaitable));
    if (ec) {
      if (stopping_ || ec == asio::error::operation_aborted) {
        co_return;
      }
      // Out of descriptors (EMFILE, ENFILE) or memory: the next accept would
      // fail the same way at once. Wait for open connections to end first.
      if (++accept_failures_ == 1 || accept_failures_ % 100 == 0) {
        spdlog::warn("kickoffd: accept failed ({} times in a row): {}; waiting 100 ms",
                     accept_failures_, ec.message());
      }
      asio::steady_timer wait(io_, std::chrono::milliseconds(100));
      co_await wait.async_wait(asio::as_tuple(asio::use_awaitable));
      continue;
    }
    accept_failures_ = 0;
    asio::co_spawn(io_, Session(std::move(socket)), [](std::exception_ptr e) {
      if (e) {
        try {
          std::rethrow_exception(e);
        } catch (const std::exception& x) {
          spdlog::error("kickoffd: a connection ended on an error: {}", ValidUtf8(x.what()));
        }
      }
    });
  }
}

asio::awaitable<void> HttpServer::ReapLoop() {
  while (!stopping_) {
    reap_timer_.expires_after(std::chrono::seconds(1));
    auto [ec] = co_await reap_timer_.async_wait(asio::as_tuple(asio::use_awaitable));
    if (ec || stopping_) {
      co_return;
    }
    if (!coordinator_.read_only()) {
      (void)coordinator_.ReapExpired(clock_());
    }
  }
}

namespace {

// PUT /v1/tasks/ID/artifacts/NAME and GET of the same: the routes that stream.
bool IsArtifactRoute(const Target& t) {
  const auto& seg = t.segments;
  return seg.size() == 5 && seg[0] == "v1" && seg[1] == "tasks" && seg[3] == "artifacts";
}

}  // namespace

bool HttpServer::HasToken(const http::fields& req) const {
  const std::string_view auth(req[http::field::authorization].data(),
                              req[http::field::authorization].size());
  const std::string_view prefix = "Bearer ";
  return auth.substr(0, prefix.size()) == prefix &&
         ConstantTimeEquals(auth.substr(prefix.size()), token_);
}

std::optional<StringResponse> HttpServer::Authenticate(const Request& req, http::verb method,
                                                       const Target& target, unsigned version) {
  const auto& seg = target.segments;
  if (seg.size() == 2 && seg[0] == "v1" && seg[1] == "health") {
    return std::nullopt;  // the one route without the token
  }
  if (HasToken(req)) {
    return std::nullopt;
  }
  const bool has_auth = !req[http::field::authorization].empty();
  const std::string_view cookie(req[http::field::cookie].data(), req[http::field::cookie].size());
  if (!has_auth && !cookie.empty()) {
    const std::string_view csrf(req[kUiCsrfHeader].data(), req[kUiCsrfHeader].size());
    Status st =
        ui_.AllowsApi(std::string_view(http::to_string(method)), target, cookie, csrf, clock_());
    return st.ok()
               ? std::nullopt
               : std::optional<StringResponse>(ErrorResponse(401, st.message(), version, false));
  }
  return ErrorResponse(401, has_auth ? "wrong token" : "a bearer token is required", version,
                       false);
}

Result<ArtifactStaging::UploadSlot> HttpServer::BeginUpload(const Target& target,
                                                            std::optional<uint64_t> length,
                                                            int64_t* size) {
  const auto& seg = target.segments;
  const std::optional<int64_t> task = ToInt(seg[2]);
  *size = target.Get("size") ? ToInt(*target.Get("size")).value_or(-1) : -1;
  const std::optional<int64_t> offset =
      target.Get("offset") ? ToInt(*target.Get("offset")) : std::optional<int64_t>(0);
  const std::string sha = target.Get("sha256").value_or("");
  const std::string attempt = target.Get("attempt_id").value_or("");
  const std::optional<std::string> partial_value = target.Get("partial");
  const bool partial = partial_value.has_value();
  Result<ArtifactStaging::UploadSlot> slot = Status::InvalidArgument(
      partial ? "a partial upload needs ?attempt_id=, offset= a number, partial=1 and a "
                "Content-Length"
              : "upload needs ?attempt_id=, size= and sha256= (and offset= a number)");
  ArtifactStaging& staging = coordinator_.staging();
  if (!task) {
    slot = Status::NotFound("no task " + seg[2]);
  } else if (partial) {
    if (partial_value == "1" && offset && length && !attempt.empty() &&
        *length <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
      slot = staging.BeginPartialUpload(*task, attempt, seg[4], *offset,
                                        static_cast<int64_t>(*length));
    }
  } else if (*size >= 0 && offset && sha.size() == 64 && !attempt.empty()) {
    slot = staging.BeginUpload(*task, attempt, seg[4], *size, *offset);
  }
  if (slot.ok() && partial) {
    *size = slot->offset + static_cast<int64_t>(*length);  // what the part holds after it
  }
  if (slot.ok() && length && *length > static_cast<uint64_t>(*size - slot->offset)) {
    staging.AbandonUpload(*slot, true);
    slot = Status::ResourceExhausted("the body (" + std::to_string(*length) +
                                     " bytes) is larger than the declared size less the offset");
  }
  return slot;
}

// Artifact upload: PUT /v1/tasks/ID/artifacts/NAME?attempt_id=&size=&sha256=[&offset=],
// streamed to disk. With offset=N the body is the file from byte N on: the rest of an upload
// cut off, or the end of a file sent in parts. A part: ?attempt_id=&offset=N&partial=1, the
// next bytes of a file still being written (a log while its match runs), with a
// Content-Length; N is what kickoffd holds of it (0 starts it again).
asio::awaitable<HttpServer::Answer> HttpServer::Upload(
    beast::tcp_stream& stream, beast::flat_buffer& buffer,
    http::request_parser<http::empty_body>& header, const Target& target) {
  const unsigned version = header.get().version();
  const bool partial = target.Get("partial").has_value();
  const std::optional<uint64_t> length =
      header.content_length() ? std::optional<uint64_t>(*header.content_length()) : std::nullopt;
  int64_t size = 0;
  Result<ArtifactStaging::UploadSlot> slot = BeginUpload(target, length, &size);
  if (!slot.ok()) {
    co_return Answer{FromStatus(slot.status(), version, false), false};
  }
  ArtifactStaging& staging = coordinator_.staging();
  http::request_parser<HashingFileBody> fp(std::move(header));
  fp.body_limit(static_cast<uint64_t>(size - slot->offset));
  const ArtifactStaging::UploadSlot owned = *slot;
  if (std::error_code fec = fp.get().body().Open(
          owned.path, owned.offset,
          [this, owned] { return coordinator_.staging().OwnsUpload(owned); }, owned.prefix)) {
    staging.AbandonUpload(owned, false);
    co_return Answer{
        ErrorResponse(507, "cannot store the upload: " + fec.message(), version, false), false};
  }
  // The body arrives in reads of up to 64 KiB (Beast reads no more than the
  // buffer's free capacity, which the header left small), each within the
  // idle timeout: a client that stops sending is dropped, and its part is
  // kept for a resumption.
  buffer.reserve(buffer.size() + (1 << 16));
  beast::error_code bec;
  while (!bec && !fp.is_done()) {
    stream.expires_after(limits_.idle_timeout);
    auto [rec, n] =
        co_await http::async_read_some(stream, buffer, fp, asio::as_tuple(asio::use_awaitable));
    bec = rec;
  }
  const bool closed = fp.get().body().Close();
  const bool keep = fp.get().keep_alive();
  auto refuse = [&](int status, const std::string& why, bool keep_part) {
    staging.AbandonUpload(owned, keep_part);
    return Answer{ErrorResponse(status, why, version, false), !bec};
  };
  if (bec == http::error::body_limit) {
    co_return refuse(413, "the body is larger than the declared size", false);
  }
  if (bec && bec.category() == beast::generic_category() && bec.value() == ECANCELED) {
    co_return Answer{ErrorResponse(409,
                                   "this upload no longer owns its file: a newer upload of the "
                                   "artifact replaced it, or its attempt ended",
                                   version, false),
                     false};
  }
  if (bec && bec.category() == beast::generic_category()) {
    co_return refuse(507, "cannot store the upload: " + bec.message(), false);
  }
  if (bec) {
    staging.AbandonUpload(owned, true);  // the client went away mid-upload: the part stays
    co_return Answer{std::nullopt, false};
  }
  if (!closed) {
    co_return refuse(507, "cannot store the upload: the file could not be closed", false);
  }
  auto& file = fp.get().body();
  if (partial) {
    Status st = staging.EndPartialUpload(owned, file.TakeHash(), file.bytes(), file.reread());
    co_return Answer{
        st.ok() ? JsonResponse(202, msg::PartReceived{file.bytes()}.ToJson(), version, keep)
                : FromStatus(st, version, keep),
        true};
  }
  Status st = staging.FinishUpload(owned, file.Digest(), size, target.Get("sha256").value_or(""),
                                   file.reread());
  co_return Answer{
      st.ok() ? JsonResponse(201, {{"stored", target.segments[4]}, {"size", size}}, version, keep)
              : FromStatus(st, version, keep),
      true};
}

// GET /v1/tasks/ID/artifacts/NAME, streamed from disk; with ?info=1 where it
// is instead (msg::ArtifactInfo).
asio::awaitable<HttpServer::Answer> HttpServer::Download(beast::tcp_stream& stream,
                                                         const Request& req, const Target& target) {
  const auto& seg = target.segments;
  const std::optional<int64_t> task = ToInt(seg[2]);
  if (target.Get("info") == "1") {
    Result<msg::ArtifactInfo> info =
        task ? coordinator_.ArtifactInfo(*task, seg[4])
             : Result<msg::ArtifactInfo>(Status::NotFound("no task " + seg[2]));
    co_return Answer{info.ok() ? JsonResponse(200, info->ToJson(), req.version(), req.keep_alive())
                               : FromStatus(info.status(), req.version(), req.keep_alive()),
                     true};
  }
  Result<rooted::Opened> opened =
      task ? coordinator_.OpenArtifact(*task, seg[4])
           : Result<rooted::Opened>(Status::NotFound("no task " + seg[2]));
  if (opened.ok()) {
    // The descriptor OpenArtifact checked is served; the path is not used again.
    http::response<http::file_body> fres{http::status::ok, req.version()};
    beast::error_code fec;
    beast::file file;
    file.native_handle(opened->fd.Release());
    fres.body().reset(std::move(file), fec);
    if (!fec) {
      fres.set(http::field::content_type, "application/octet-stream");
      fres.set(kNoSniffHeader, "nosniff");
      fres.keep_alive(req.keep_alive());
      fres.prepare_payload();
      const bool keep = fres.keep_alive();
      stream.expires_after(std::chrono::minutes(30));
      const beast::error_code wec =
          co_await WriteResponse(stream, fres, req.method() == http::verb::head);
      Answer sent;
      sent.sent = true;
      sent.keep = !wec && keep;
      co_return sent;
    }
    opened = Status::IoError("cannot read the stored artifact: " + fec.message());
  }
  co_return Answer{FromStatus(opened.status(), req.version(), req.keep_alive()), true};
}

asio::awaitable<HttpServer::Answer> HttpServer::UiWithBody(beast::tcp_stream& stream,
                                                           beast::flat_buffer& buffer,
                                                           HeaderParser& header,
                                                           const Target& target) {
  const unsigned version = header.get().version();
  if (!HasToken(header.get())) {
    co_return Answer{ErrorResponse(401, "a bearer token is required", version, false), false};
  }
  const std::string too_large =
      "the body is larger than " + std::to_string(UiRouter::kMaxBody) + " bytes";
  if (header.content_length() && *header.content_length() > UiRouter::kMaxBody) {
    co_return Answer{ErrorResponse(413, too_large, version, false), false};
  }
  http::request_parser<http::string_body> sp(std::move(header));
  sp.body_limit(UiRouter::kMaxBody);
  auto [bec, bn] =
      co_await http::async_read(stream, buffer, sp, asio::as_tuple(asio::use_awaitable));
  if (bec == http::error::body_limit) {
    co_return Answer{ErrorResponse(413, too_large, version, false), false};
  }
  if (bec) {
    co_return Answer{std::nullopt, false};
  }
  co_return Ui(sp.get(), sp.get().keep_alive(), target, http::verb::post, false);
}

HttpServer::Answer HttpServer::Ui(const http::request_header<>& req, bool keep_alive,
                                  const Target& target, http::verb method, bool announced) {
  const unsigned version = req.version();
  if (announced) {
    return Answer{ErrorResponse(413, "the dashboard's routes take no body", version, false), false};
  }
  auto field = [&](auto name) { return std::string_view(req[name].data(), req[name].size()); };
  const UiRequest ui{.method = std::string_view(http::to_string(method)),
                     .target = target,
                     .cookie = field(http::field::cookie),
                     .csrf = field(kUiCsrfHeader),
                     .if_none_match = field(http::field::if_none_match),
                     .bearer = HasToken(req),
                     .now_ms = clock_()};
  UiResponse r;
  try {
    r = ui_.Handle(ui);
  } catch (const std::exception& e) {
    // As Respond does: a fault of ours, an id to quote, the connection stays.
    const std::string id = NextErrorId();
    spdlog::error("kickoffd: error {}: {} {}: {}", id, std::string(ui.method),
                  ValidUtf8(RedactTarget(req.target())), ValidUtf8(e.what()));
    r.status = 500;
    r.content_type = "text/plain; charset=utf-8";
    r.body = "internal error " + id + " (kickoffd's log has it)\n";
  }
  return Answer{FromUi(std::move(r), version, keep_alive), true};
}

// Everything else: a route of the table, with at most a small JSON body.
asio::awaitable<HttpServer::Answer> HttpServer::JsonRequest(
    beast::tcp_stream& stream, beast::flat_buffer& buffer,
    http::request_parser<http::empty_body>& header, const Target& target,
    const std::string& target_text, http::verb method, bool announced) {
  const unsigned version = header.get().version();
  const bool keep = header.get().keep_alive();
  const std::optional<bool> takes_body = router_.TakesBody(http::to_string(method), target);
  if (!takes_body) {
    // No such route: the router's 404 says why, the body stays unread.
    co_return Answer{Respond(router_, method, target_text, "", version, keep), !announced};
  }
  if (!*takes_body) {
    // A GET (one with a body was refused before).
    if (readers_ != nullptr && IsLongRead(method, target)) {
      // Runs on a reader thread; this coroutine goes on here once it is done.
      asio::awaitable<StringResponse> read = ReadElsewhere(method, target_text, version, keep);
      StringResponse res =
          co_await asio::co_spawn(readers_->get_executor(), std::move(read), asio::use_awaitable);
      co_return Answer{std::move(res), true};
    }
    co_return Answer{Respond(router_, method, target_text, "", version, keep), true};
  }
  const std::string too_large =
      "the body is larger than " + std::to_string(limits_.max_json_body) + " bytes";
  if (header.content_length() && *header.content_length() > limits_.max_json_body) {
    co_return Answer{ErrorResponse(413, too_large, version, false), false};
  }
  http::request_parser<http::string_body> sp(std::move(header));
  sp.body_limit(limits_.max_json_body);
  auto [bec, bn] =
      co_await http::async_read(stream, buffer, sp, asio::as_tuple(asio::use_awaitable));
  if (bec == http::error::body_limit) {
    co_return Answer{ErrorResponse(413, too_large, version, false), false};
  }
  if (bec) {
    co_return Answer{std::nullopt, false};
  }
  co_return Answer{Respond(router_, method, target_text, sp.get().body(), version, keep), true};
}

bool HttpServer::IsLongRead(http::verb method, const Target& target) const {
  if (method != http::verb::get) {
    return false;
  }
  const auto& s = target.segments;
  return s.size() == 4 && s[0] == "v1" && s[1] == "batches" &&
         (s[3] == "results" || s[3] == "report");
}

asio::awaitable<StringResponse> HttpServer::ReadElsewhere(http::verb method,
                                                          std::string target_text, unsigned version,
                                                          bool keep) {
  std::unique_ptr<Coordinator> reader;
  {
    std::lock_guard<std::mutex> lock(idle_readers_mu_);
    if (!idle_readers_.empty()) {
      reader = std::move(idle_readers_.back());
      idle_readers_.pop_back();
    }
  }
  if (reader == nullptr) {
    Result<std::unique_ptr<Coordinator>> opened = open_reader_();
    if (!opened.ok()) {
      co_return FromStatus(opened.status().WithPrefix("kickoffd's reader of its database"), version,
                           keep);
    }
    reader = std::move(*opened);
  }
  reader->ForgetSequentialTests();
  StringResponse res;
  {
    ApiRouter router(*reader);
    router.SetReporter(reporter_);
    res = Respond(router, method, target_text, "", version, keep);
  }
  {
    std::lock_guard<std::mutex> lock(idle_readers_mu_);
    idle_readers_.push_back(std::move(reader));
  }
  co_return res;
}

asio::awaitable<HttpServer::Answer> HttpServer::Dispatch(beast::tcp_stream& stream,
                                                         beast::flat_buffer& buffer,
                                                         HeaderParser& header,
                                                         const std::string& target_text) {
  const Request& req = header.get();
  const unsigned version = req.version();
  // A target that cannot be read routes nowhere, and the router's 400 says why.
  Result<Target> parsed = ParseTarget(target_text);
  const Target target = parsed.ok() ? *std::move(parsed) : Target{};
  // HEAD is GET without the body: routed and authenticated as GET.
  const http::verb method = req.method() == http::verb::head ? http::verb::get : req.method();
  const bool announced = req.chunked() || header.content_length().value_or(0) > 0;
  if (UiRouter::Handles(target)) {
    if (announced && UiRouter::TakesBody(http::to_string(method), target)) {
      co_return co_await UiWithBody(stream, buffer, header, target);
    }
    co_return Ui(req, req.keep_alive(), target, method, announced);
  }
  if (std::optional<StringResponse> refused = Authenticate(req, method, target, version)) {
    co_return Answer{std::move(refused), !announced};
  }
  if (IsArtifactRoute(target) && method == http::verb::put) {
    co_return co_await Upload(stream, buffer, header, target);
  }
  if (method == http::verb::get && announced) {
    co_return Answer{ErrorResponse(400, std::string(req.method_string()) + " requests take no body",
                                   version, false),
                     false};
  }
  if (IsArtifactRoute(target) && method == http::verb::get) {
    co_return co_await Download(stream, req, target);
  }
  co_return co_await JsonRequest(stream, buffer, header, target, target_text, method, announced);
}

asio::awaitable<void> HttpServer::Session(tcp::socket socket) {
  beast::error_code nec;
  socket.set_option(tcp::no_delay(true), nec);  // answers leave at once, not after a delayed ACK
  beast::tcp_stream stream(std::move(socket));
  beast::flat_buffer buffer;
  auto tuple = asio::as_tuple(asio::use_awaitable);
  while (true) {
    stream.expires_after(limits_.idle_timeout);
    http::request_parser<http::empty_body> header;
    header.header_limit(64 * 1024);
    header.body_limit(boost::none);
    auto [rec, rn] = co_await http::async_read_header(stream, buffer, header, tuple);
    if (rec) {
      break;  // closed, timed out, or not HTTP
    }
    // The request is moved from once a body is read: what the answer needs, first.
    const std::string target_text(header.get().target());
    const bool head = header.get().method() == http::verb::head;
    const bool announced = header.get().chunked() || header.content_length().value_or(0) > 0;
    Answer answer = co_await Dispatch(stream, buffer, header, target_text);
    // The buffer stays with the connection between requests. One that an
    // upload (reads of 64 KiB) or a large body grew is given back: 16,000
    // idle worker connections kept 64 KiB each (790 MB, bench/fleet_bench).
    if (buffer.capacity() > kIdleBufferBytes) {
      buffer.shrink_to_fit();
    }
    if (answer.sent && answer.keep) {
      continue;
    }
    if (!answer.response) {
      break;  // the client went away, or the answer went and the connection ends
    }
    const bool unread = announced && !answer.body_read;
    if (unread) {
      answer.response->keep_alive(false);  // the rest of the stream is that body
    }
    if (!co_await Write(stream, *answer.response, unread, head)) {
      break;
    }
  }
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_send, ec);
}

asio::awaitable<bool> HttpServer::Write(beast::tcp_stream& stream, StringResponse& res,
                                        bool unread_body, bool head) {
  const bool keep = res.keep_alive();
  auto tuple = asio::as_tuple(asio::use_awaitable);
  beast::error_code wec = co_await WriteResponse(stream, res, head);
  if (!wec && !keep && unread_body) {
    // The client may still be sending the body it was refused: read and
    // drop up to 64 MiB of it (for at most 5 s) so that it gets to read
    // the answer instead of a reset connection. Into the one buffer of all
    // connections: a thousand refused at once hold nothing each.
    stream.socket().shutdown(tcp::socket::shutdown_send, wec);
    stream.expires_after(std::chrono::seconds(5));
    size_t drained = 0;
    while (drained < (size_t{64} << 20)) {
      auto [dec, got] = co_await stream.async_read_some(asio::buffer(discard_), tuple);
      if (dec) {
        break;
      }
      drained += got;
    }
    co_return false;
  }
  co_return !wec && keep;
}

StringResponse HttpServer::Respond(const ApiRouter& router, http::verb method,
                                   const std::string& target_text, const std::string& body_text,
                                   unsigned version, bool keep) {
  try {
    return ToHttp(router.Handle(http::to_string(method), target_text, body_text, clock_()), version,
                  keep);
  } catch (const std::exception& e) {
    // A fault of ours, not of the request: the client gets an id to quote,
    // the log has the id with what went wrong, and the connection stays.
    const std::string id = NextErrorId();
    spdlog::error("kickoffd: error {}: {} {}: {}", id, std::string(http::to_string(method)),
                  ValidUtf8(RedactTarget(target_text)), ValidUtf8(e.what()));
    return JsonResponse(500,
                        {{"error", "internal"},
                         {"error_id", id},
                         {"detail", "internal error " + id + " (kickoffd's log has it)"}},
                        version, keep);
  }
}

std::string HttpServer::NextErrorId() {
  char buf[32];
  std::snprintf(buf, sizeof buf, "E%llx-%llu", static_cast<unsigned long long>(clock_()),
                static_cast<unsigned long long>(++errors_));
  return buf;
}

}  // namespace kickoff::orchestrator
