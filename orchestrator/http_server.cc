#include "orchestrator/http_server.h"

#include <boost/asio/experimental/awaitable_operators.hpp>
#include <boost/beast/core.hpp>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <limits>
#include <optional>

#include <spdlog/spdlog.h>

#include "core/messages.h"
#include "core/strict_json.h"
#include "core/utf8.h"
#include "orchestrator/upload_body.h"

namespace kickoff::orchestrator {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::ip::tcp;
using nlohmann::json;

using StringResponse = http::response<http::string_body>;

int FromHex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string PercentDecode(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && FromHex(s[i + 1]) >= 0 && FromHex(s[i + 2]) >= 0) {
      out += static_cast<char>(FromHex(s[i + 1]) * 16 + FromHex(s[i + 2]));
      i += 2;
    } else if (s[i] == '+') {
      out += ' ';
    } else {
      out += s[i];
    }
  }
  return out;
}

std::optional<int64_t> ToInt(std::string_view s) {
  int64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) {
    return std::nullopt;
  }
  return v;
}

std::string_view ErrorCode(int status) {
  switch (status) {
    case 400:
      return "bad_request";
    case 401:
      return "unauthorized";
    case 404:
      return "not_found";
    case 405:
      return "method_not_allowed";
    case 409:
      return "conflict";
    case 410:
      return "gone";
    case 413:
      return "payload_too_large";
    case 503:
      return "unavailable";
    case 507:
      return "insufficient_storage";
    default:
      return "internal";
  }
}

StringResponse JsonResponse(int status, const json& body, unsigned version, bool keep_alive) {
  StringResponse res{static_cast<http::status>(status), version};
  res.set(http::field::content_type, "application/json");
  res.set(http::field::server, "kickoffd");
  res.keep_alive(keep_alive);
  res.body() = DumpJson(body);  // a detail may quote bytes of the request that are not UTF-8
  res.prepare_payload();
  return res;
}

StringResponse ErrorResponse(int status, const std::string& detail, unsigned version,
                             bool keep_alive) {
  return JsonResponse(status, {{"error", std::string(ErrorCode(status))}, {"detail", detail}},
                      version, keep_alive);
}

StringResponse FromStatus(const Status& s, unsigned version, bool keep_alive) {
  return ErrorResponse(HttpStatusFor(s.code()), s.message(), version, keep_alive);
}

template <typename T>
StringResponse FromResult(const Result<T>& r, int ok_status, unsigned version, bool keep_alive) {
  if (!r.ok()) {
    return FromStatus(r.status(), version, keep_alive);
  }
  return JsonResponse(ok_status, *r, version, keep_alive);
}

}  // namespace

Target ParseTarget(std::string_view target) {
  Target t;
  std::string_view path = target.substr(0, target.find('?'));
  size_t start = 0;
  while (start < path.size()) {
    size_t end = path.find('/', start);
    std::string_view seg =
        path.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    if (!seg.empty()) {
      t.segments.push_back(PercentDecode(seg));
    }
    if (end == std::string_view::npos) {
      break;
    }
    start = end + 1;
  }
  if (auto q = target.find('?'); q != std::string_view::npos) {
    std::string_view query = target.substr(q + 1);
    size_t s = 0;
    while (s <= query.size()) {
      size_t e = query.find('&', s);
      std::string_view kv =
          query.substr(s, e == std::string_view::npos ? std::string_view::npos : e - s);
      if (!kv.empty()) {
        size_t eq = kv.find('=');
        t.query[PercentDecode(kv.substr(0, eq))] =
            eq == std::string_view::npos ? "" : PercentDecode(kv.substr(eq + 1));
      }
      if (e == std::string_view::npos) {
        break;
      }
      s = e + 1;
    }
  }
  return t;
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  volatile unsigned char diff = static_cast<unsigned char>(a.size() != b.size());
  const size_t n = std::max(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) {
    unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff = static_cast<unsigned char>(diff | (x ^ y));
  }
  return diff == 0;
}

int HttpStatusFor(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return 200;
    case StatusCode::kInvalidArgument:
      return 400;
    case StatusCode::kPermissionDenied:
      return 401;
    case StatusCode::kNotFound:
      return 404;
    case StatusCode::kFailedPrecondition:
    case StatusCode::kAlreadyExists:
      return 409;
    case StatusCode::kCancelled:
      return 410;
    case StatusCode::kResourceExhausted:
      return 413;
    case StatusCode::kUnavailable:
      return 503;
    default:
      return 500;
  }
}

HttpServer::HttpServer(asio::io_context& io, Coordinator& coordinator, std::string token,
                       Clock clock, HttpLimits limits)
    : io_(io),
      coordinator_(coordinator),
      token_(std::move(token)),
      clock_(std::move(clock)),
      limits_(limits),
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
    const auto& req = header.get();
    const std::string target_text(req.target());  // req is moved from once the body is read
    const unsigned version = req.version();
    const Target target = ParseTarget(std::string_view(req.target().data(), req.target().size()));
    const auto& seg = target.segments;
    const auto method = req.method();
    const bool has_body = req.has_content_length() || req.chunked();
    std::optional<StringResponse> res;
    bool body_read = false;  // whether the request's body has been consumed

    auto segment_is = [&](size_t i, const char* s) { return seg.size() > i && seg[i] == s; };
    const bool health = seg.size() == 2 && segment_is(0, "v1") && segment_is(1, "health");
    // Authentication, on everything but health.
    if (!health) {
      std::string_view auth(req[http::field::authorization].data(),
                            req[http::field::authorization].size());
      const std::string_view prefix = "Bearer ";
      if (auth.substr(0, prefix.size()) != prefix ||
          !ConstantTimeEquals(auth.substr(prefix.size()), token_)) {
        res = ErrorResponse(401, auth.empty() ? "a bearer token is required" : "wrong token",
                            version, false);
      }
    }

    // Artifact upload: PUT /v1/tasks/ID/artifacts/NAME?attempt_id=&size=&sha256=[&offset=],
    // streamed to disk. With offset=N the body is the file from byte N on: the rest of an upload
    // cut off, or the end of a file sent in parts. A part: ?attempt_id=&offset=N&partial=1, the
    // next bytes of a file still being written (a log while its match runs), with a
    // Content-Length; N is what kickoffd holds of it (0 starts it again).
    const bool artifact_route = seg.size() == 5 && segment_is(0, "v1") && segment_is(1, "tasks") &&
                                segment_is(3, "artifacts");
    if (!res && artifact_route && method == http::verb::put) {
      auto task = ToInt(seg[2]);
      auto size = target.Get("size") ? ToInt(*target.Get("size")) : std::nullopt;
      auto offset =
          target.Get("offset") ? ToInt(*target.Get("offset")) : std::optional<int64_t>(0);
      const std::string sha = target.Get("sha256").value_or("");
      const std::string attempt = target.Get("attempt_id").value_or("");
      const std::optional<std::string> partial_value = target.Get("partial");
      const bool partial = partial_value.has_value();
      Result<Coordinator::UploadSlot> slot = Status::InvalidArgument(
          partial ? "a partial upload needs ?attempt_id=, offset= a number, partial=1 and a "
                    "Content-Length"
                  : "upload needs ?attempt_id=, size= and sha256= (and offset= a number)");
      const auto length = header.content_length();
      if (!task) {
        slot = Status::NotFound("no task " + seg[2]);
      } else if (partial) {
        if (partial_value == "1" && offset && length && !attempt.empty() &&
            *length <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
          slot = coordinator_.BeginPartialUpload(*task, attempt, seg[4], *offset,
                                                 static_cast<int64_t>(*length));
        }
      } else if (size && offset && sha.size() == 64 && !attempt.empty()) {
        slot = coordinator_.BeginUpload(*task, attempt, seg[4], *size, *offset);
      }
      if (slot.ok() && partial) {
        size = slot->offset + static_cast<int64_t>(*length);  // what the part holds after it
      }
      if (slot.ok() && length && *length > static_cast<uint64_t>(*size - slot->offset)) {
        coordinator_.AbandonUpload(*slot, true);
        slot =
            Status::ResourceExhausted("the body (" + std::to_string(*header.content_length()) +
                                      " bytes) is larger than the declared size less the offset");
      }
      if (!slot.ok()) {
        res = FromStatus(slot.status(), version, false);
      } else {
        http::request_parser<HashingFileBody> fp(std::move(header));
        fp.body_limit(static_cast<uint64_t>(*size - slot->offset));
        const Coordinator::UploadSlot owned = *slot;
        if (std::error_code fec = fp.get().body().Open(
                owned.path, owned.offset,
                [this, owned] { return coordinator_.OwnsUpload(owned); }, owned.prefix)) {
          coordinator_.AbandonUpload(owned, false);
          res = ErrorResponse(507, "cannot store the upload: " + fec.message(), version, false);
        } else {
          // The body arrives in reads of up to 64 KiB (Beast reads no more
          // than the buffer's free capacity, which the header left small),
          // each within the idle timeout: a client that stops sending is
          // dropped, and its part is kept for a resumption.
          buffer.reserve(buffer.size() + (1 << 16));
          beast::error_code bec;
          while (!bec && !fp.is_done()) {
            stream.expires_after(limits_.idle_timeout);
            auto [rec2, bn] = co_await http::async_read_some(stream, buffer, fp, tuple);
            bec = rec2;
          }
          body_read = !bec;
          const bool closed = fp.get().body().Close();
          if (bec == http::error::body_limit) {
            coordinator_.AbandonUpload(owned, false);
            res = ErrorResponse(413, "the body is larger than the declared size", version, false);
          } else if (bec && bec.category() == beast::generic_category() &&
                     bec.value() == ECANCELED) {
            res = ErrorResponse(409,
                                "this upload no longer owns its file: a newer upload of the "
                                "artifact replaced it, or its attempt ended",
                                version, false);
          } else if (bec && bec.category() == beast::generic_category()) {
            coordinator_.AbandonUpload(owned, false);
            res = ErrorResponse(507, "cannot store the upload: " + bec.message(), version, false);
          } else if (bec) {
            coordinator_.AbandonUpload(owned, true);
            break;  // the client went away mid-upload: the part stays for a resumption
          } else if (!closed) {
            coordinator_.AbandonUpload(owned, false);
            res = ErrorResponse(507, "cannot store the upload: the file could not be closed",
                                version, false);
          } else if (partial) {
            auto& part = fp.get().body();
            const int64_t reread = part.reread();
            Status s = coordinator_.EndPartialUpload(owned, part.TakeHash(), part.bytes(), reread);
            res = s.ok() ? JsonResponse(202, msg::PartReceived{part.bytes()}.ToJson(), version,
                                        fp.get().keep_alive())
                         : FromStatus(s, version, fp.get().keep_alive());
          } else {
            auto& file = fp.get().body();
            const int64_t reread = file.reread();
            Status s = coordinator_.FinishUpload(owned, file.Digest(), *size, sha, reread);
            res = s.ok() ? JsonResponse(201, {{"stored", seg[4]}, {"size", *size}}, version,
                                        fp.get().keep_alive())
                         : FromStatus(s, version, fp.get().keep_alive());
          }
        }
      }
    } else if (!res && artifact_route && method == http::verb::get && !has_body) {
      auto task = ToInt(seg[2]);
      Result<std::string> path = task ? coordinator_.ArtifactPath(*task, seg[4])
                                      : Result<std::string>(Status::NotFound("no task " + seg[2]));
      if (path.ok()) {
        http::response<http::file_body> fres{http::status::ok, version};
        beast::error_code fec;
        fres.body().open(path->c_str(), beast::file_mode::scan, fec);
        if (!fec) {
          fres.set(http::field::content_type, "application/octet-stream");
          fres.keep_alive(req.keep_alive());
          fres.prepare_payload();
          bool keep = fres.keep_alive();
          stream.expires_after(std::chrono::minutes(30));
          auto [wec, n] = co_await http::async_write(stream, fres, tuple);
          if (wec || !keep) {
            break;
          }
          continue;
        }
        path = Status::IoError("cannot read the stored artifact: " + fec.message());
      }
      res = FromStatus(path.status(), version, req.keep_alive());
    }

    std::string body_text;
    if (!res && header.content_length() && *header.content_length() > limits_.max_json_body) {
      res = ErrorResponse(
          413, "the body is larger than " + std::to_string(limits_.max_json_body) + " bytes",
          version, false);
    }
    if (!res) {
      // Everything else has (at most) a small JSON body.
      http::request_parser<http::string_body> sp(std::move(header));
      sp.body_limit(limits_.max_json_body);
      auto [bec, bn] = co_await http::async_read(stream, buffer, sp, tuple);
      body_read = !bec;
      if (bec == http::error::body_limit) {
        res = ErrorResponse(
            413, "the body is larger than " + std::to_string(limits_.max_json_body) + " bytes",
            version, false);
      } else if (bec) {
        break;
      } else {
        body_text = std::move(sp.get().body());
        res = Respond(method, target_text, target, body_text, version, sp.get().keep_alive());
      }
    }
    const bool keep = res->keep_alive();
    auto [wec, n] = co_await http::async_write(stream, *res, tuple);
    if (!wec && !keep && has_body && !body_read) {
      // The client may still be sending the body it was refused: read and
      // drop up to 64 MiB of it (for at most 5 s) so that it gets to read
      // the answer instead of a reset connection.
      stream.socket().shutdown(tcp::socket::shutdown_send, wec);
      stream.expires_after(std::chrono::seconds(5));
      std::vector<char> scratch(1 << 16);
      size_t drained = 0;
      while (drained < (size_t{64} << 20)) {
        auto [dec, got] = co_await stream.async_read_some(asio::buffer(scratch), tuple);
        if (dec) {
          break;
        }
        drained += got;
      }
      break;
    }
    if (wec || !keep) {
      break;
    }
  }
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_send, ec);
}

StringResponse HttpServer::Route(http::verb method, const std::string& target_text,
                                 const Target& target, const std::string& body_text,
                                 unsigned version, bool keep) {
  const auto& seg = target.segments;
  const bool health = seg.size() == 2 && seg[0] == "v1" && seg[1] == "health";
  std::optional<StringResponse> res;
  const int64_t now = clock_();
  json body;
  auto parse = [&]() -> Status {
    if (body_text.empty() || method != http::verb::post) {
      body = json::object();
      return Status::Ok();
    }
    Result<json> j = ParseStrictJson(body_text, "body");
    if (!j.ok()) {
      return j.status();
    }
    body = std::move(j).value();
    return Status::Ok();
  };
  auto id_at = [&](size_t i) { return seg.size() > i ? ToInt(seg[i]) : std::nullopt; };
  const bool get = method == http::verb::get;
  const bool post = method == http::verb::post;
  if (!body_text.empty() && method != http::verb::post) {
    res = ErrorResponse(400, std::string(http::to_string(method)) + " requests take no body",
                        version, keep);
  } else if (Status ps = parse(); !ps.ok()) {
    res = FromStatus(ps, version, keep);
  } else if (health && get) {
    res = JsonResponse(200, {{"ok", true}}, version, keep);
  } else if (seg.size() == 1 && seg[0] == "metrics" && get) {
    StringResponse m{http::status::ok, version};
    m.set(http::field::content_type, "text/plain; version=0.0.4");
    m.keep_alive(keep);
    m.body() = coordinator_.Metrics();
    m.prepare_payload();
    res = std::move(m);
  } else if (seg.size() < 2 || seg[0] != "v1") {
    res = ErrorResponse(404, "no route " + target_text, version, keep);
  } else if (seg.size() == 2 && seg[1] == "batches" && post) {
    res = FromResult(coordinator_.Submit(body, now), 201, version, keep);
  } else if (seg.size() == 2 && seg[1] == "batches" && get) {
    const std::optional<std::string> label = target.Get("label");
    const int64_t last = ToInt(target.Get("last").value_or("0")).value_or(0);
    res = FromResult(coordinator_.ListBatches(label, last), 200, version, keep);
  } else if (seg.size() >= 3 && seg[1] == "batches" && !id_at(2)) {
    res = ErrorResponse(404, "no batch " + seg[2], version, keep);
  } else if (seg.size() == 3 && seg[1] == "batches" && get) {
    res = FromResult(coordinator_.ShowBatch(*id_at(2), now), 200, version, keep);
  } else if (seg.size() == 4 && seg[1] == "batches" && seg[3] == "cancel" && post) {
    res = FromResult(coordinator_.Cancel(*id_at(2), now), 200, version, keep);
  } else if (seg.size() == 4 && seg[1] == "batches" && seg[3] == "retry" && post) {
    res = FromResult(coordinator_.Retry(*id_at(2), now), 200, version, keep);
  } else if (seg.size() == 4 && seg[1] == "batches" && seg[3] == "results" && get) {
    res = FromResult(coordinator_.Results(*id_at(2)), 200, version, keep);
  } else if (seg.size() == 2 && seg[1] == "datasets" && get) {
    const std::optional<std::string> team = target.Get("team");
    const std::optional<std::string> batch_text = target.Get("batch");
    const std::optional<int64_t> batch = batch_text ? ToInt(*batch_text) : std::nullopt;
    if (batch_text && !batch) {
      res = ErrorResponse(400, "batch: not a batch id: " + *batch_text, version, keep);
    } else {
      const bool with_shards = target.Get("shards") == "1";
      res = FromResult(coordinator_.Datasets(team, batch, with_shards), 200, version, keep);
    }
  } else if (seg.size() == 2 && seg[1] == "models" && get) {
    const std::optional<std::string> team = target.Get("team");
    std::vector<int64_t> batches;
    bool bad_batch = false;
    const std::string list = target.Get("batch").value_or("");
    if (target.Get("batch")) {
      for (size_t start = 0; start <= list.size();) {
        size_t end = std::min(list.find(',', start), list.size());
        auto id = ToInt(list.substr(start, end - start));
        bad_batch = bad_batch || !id;
        if (id) {
          batches.push_back(*id);
        }
        start = end + 1;
      }
    }
    if (bad_batch) {
      res = ErrorResponse(400, "batch: not a list of batch ids: " + list, version, keep);
    } else {
      const bool curves = target.Get("curves") == "1";
      res = FromResult(coordinator_.Models(team, batches, curves), 200, version, keep);
    }
  } else if (seg.size() == 2 && seg[1] == "lease" && post) {
    res = FromResult(coordinator_.Lease(body, now), 200, version, keep);
  } else if (seg.size() >= 3 && seg[1] == "tasks" && !id_at(2)) {
    res = ErrorResponse(404, "no task " + seg[2], version, keep);
  } else if (seg.size() == 4 && seg[1] == "tasks" && seg[3] == "heartbeat" && post) {
    Status s = coordinator_.Heartbeat(*id_at(2), body, now);
    res = s.ok() ? JsonResponse(200, msg::HeartbeatReply{coordinator_.options().lease_ms}.ToJson(),
                                version, keep)
                 : FromStatus(s, version, keep);
  } else if (seg.size() == 4 && seg[1] == "tasks" && seg[3] == "release" && post) {
    Status s = coordinator_.Release(*id_at(2), body, now);
    res = s.ok() ? JsonResponse(200, {{"ok", true}}, version, keep)
                 : FromStatus(s, version, keep);
  } else if (seg.size() == 5 && seg[1] == "tasks" && seg[3] == "uploads" && get) {
    const std::string attempt = target.Get("attempt_id").value_or("");
    res =
        FromResult(coordinator_.UploadState(*id_at(2), attempt, seg[4]), 200, version, keep);
  } else if (seg.size() == 4 && seg[1] == "tasks" && seg[3] == "complete" && post) {
    res = FromResult(coordinator_.Complete(*id_at(2), body, now), 200, version, keep);
  } else {
    res = ErrorResponse(
        404,
        "no route " + std::string(http::to_string(method)) + " " + target_text,
        version, keep);
  }
  return std::move(*res);
}

StringResponse HttpServer::Respond(http::verb method, const std::string& target_text,
                                   const Target& target, const std::string& body_text,
                                   unsigned version, bool keep) {
  try {
    return Route(method, target_text, target, body_text, version, keep);
  } catch (const std::exception& e) {
    // A fault of ours, not of the request: the client gets an id to quote,
    // the log has the id with what went wrong, and the connection stays.
    const std::string id = NextErrorId();
    spdlog::error("kickoffd: error {}: {} {}: {}", id, std::string(http::to_string(method)),
                  ValidUtf8(target_text), ValidUtf8(e.what()));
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
