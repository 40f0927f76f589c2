// HttpServer: kickoffd's HTTP/1.1 API on Boost.Beast (C++20 coroutines on
// one io_context thread, the long reads of large batches on two reader
// threads: SetReader): versioned routes under /v1/, JSON bodies, bearer
// token authentication on everything but /v1/health (or the dashboard's
// session cookie where UiRouter::AllowsApi lets it), the dashboard's pages
// (ui_routes.h), errors as
// {"error": CODE, "detail": "..."}, artifact uploads streamed to disk with
// their size and sha256 checked, downloads streamed from disk.
//
// A request goes: its head read; authenticated (token, or the dashboard's
// session); routed; only then its body read, up to its route's limit (a
// POST's JSON: max_json_body; an upload: its declared size; POST
// /v1/ui/codes: UiRouter::kMaxBody). A route that takes no body (every GET,
// every other dashboard route) refuses one unread, as
// do a failed authentication and a route that does not exist: the answer
// goes at once and the connection ends after it (what the client still
// sends is drained into one buffer shared by all connections, not kept).
// HEAD is answered here for every GET route, dashboard page, asset and
// download: the GET answer's status and headers (Content-Length of its
// body) without the body. API and download answers carry
// X-Content-Type-Options: nosniff.
//
// Status codes: 400 bad input (the detail names the JSON pointer), 401 no or
// wrong token, 404 unknown route or object, 409 stale attempt, 410 a task of a
// cancelled batch, 413 body too large, 500 anything else (with an error_id that
// kickoffd's log line also has).
#ifndef KICKOFF_ORCHESTRATOR_HTTP_SERVER_H_
#define KICKOFF_ORCHESTRATOR_HTTP_SERVER_H_

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/secret.h"
#include "core/status.h"
#include "orchestrator/api_routes.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/ui_access.h"
#include "orchestrator/ui_routes.h"

namespace kickoff::orchestrator {

struct HttpLimits {
  size_t max_json_body = 1 << 20;  // 1 MiB
  std::chrono::seconds idle_timeout{120};
};

class HttpServer {
 public:
  using Clock = std::function<int64_t()>;  // Unix milliseconds

  // `ui` for the dashboard's logins (UiAccessOptions::secure_cookie behind
  // a TLS proxy).
  HttpServer(boost::asio::io_context& io, Coordinator& coordinator, std::string token, Clock clock,
             HttpLimits limits = {}, UiAccessOptions ui = {});

  // Binds address:port (port 0 picks one). InvalidArgument for a bad address,
  // Unavailable when the port is taken.
  Status Listen(const std::string& address, uint16_t port);
  uint16_t port() const { return port_; }
  // Starts accepting and the lease reaper (every second).
  void Start();
  // Stops accepting; open connections end after their current request.
  void Stop();
  void SetReporter(BatchReporter reporter) {
    reporter_ = reporter;
    router_.SetReporter(std::move(reporter));
  }
  // The reads that take long on a large batch (GET /v1/batches/B/results and /report: for
  // 10,000 matches about 0.3 s for the brief rows, 3 s for whole ones, 0.15 s for the report)
  // then run on two threads of their own, each on a read-only coordinator that `open` gives
  // (Coordinator::OpenReadOnly on the same database: each request reads what is committed when
  // it starts), so that the workers' leases, heartbeats and completions do not wait behind
  // them. The readers are kept between requests (their SQLite caches warm), at most one per
  // thread, and forget the sequential tests they followed before each. Without it the long reads
  // run on the I/O thread with the rest. Call before Start().
  using ReaderFactory = std::function<Result<std::unique_ptr<Coordinator>>()>;
  void SetReader(ReaderFactory open);

 private:
  using StringResponse = boost::beast::http::response<boost::beast::http::string_body>;
  using Request = boost::beast::http::request<boost::beast::http::empty_body>;
  using HeaderParser = boost::beast::http::request_parser<boost::beast::http::empty_body>;
  // What a request comes to.
  struct Answer {
    Answer() = default;
    Answer(std::optional<StringResponse> r, bool read) : response(std::move(r)), body_read(read) {}
    std::optional<StringResponse> response;  // to write; none: the connection ends here
    bool body_read = false;                  // the request's body was consumed
    bool sent = false;                       // a download: the answer went already,
    bool keep = false;                       // and the connection goes on
  };

  boost::asio::awaitable<void> AcceptLoop();
  // Reads a request's head, hands it to Dispatch, writes the answer (of a
  // HEAD only its head); until the connection ends.
  boost::asio::awaitable<void> Session(boost::asio::ip::tcp::socket socket);
  boost::asio::awaitable<void> ReapLoop();
  // A request whose head is read: to Ui, or authenticated and then to
  // Upload, Download or JsonRequest; refused unread where no body is taken.
  boost::asio::awaitable<Answer> Dispatch(boost::beast::tcp_stream& stream,
                                          boost::beast::flat_buffer& buffer, HeaderParser& header,
                                          const std::string& target_text);
  // Whether the request carries kickoffd's bearer token.
  bool HasToken(const boost::beast::http::fields& req) const;
  // 401 unless the request has the token, is the health check, or comes
  // from a dashboard session that may make it (`method`: HEAD as GET).
  std::optional<StringResponse> Authenticate(const Request& req, boost::beast::http::verb method,
                                             const Target& target, unsigned version);
  // A dashboard route (UiRouter), which takes no body: one announced is
  // refused (413) unread. POST /v1/ui/codes's is read (UiRouter::kMaxBody)
  // and dropped when the token comes with it, else refused (401) unread.
  boost::asio::awaitable<Answer> UiWithBody(boost::beast::tcp_stream& stream,
                                            boost::beast::flat_buffer& buffer, HeaderParser& header,
                                            const Target& target);
  Answer Ui(const boost::beast::http::request_header<>& req, bool keep_alive, const Target& target,
            boost::beast::http::verb method, bool announced);
  // The staging slot an upload's query asks for; `size` is what the file
  // holds once the body is in.
  Result<ArtifactStaging::UploadSlot> BeginUpload(const Target& target,
                                                  std::optional<uint64_t> length, int64_t* size);
  boost::asio::awaitable<Answer> Upload(boost::beast::tcp_stream& stream,
                                        boost::beast::flat_buffer& buffer, HeaderParser& header,
                                        const Target& target);
  // GET (or HEAD) of an artifact.
  boost::asio::awaitable<Answer> Download(boost::beast::tcp_stream& stream, const Request& req,
                                          const Target& target);
  // An ApiRouter route: 404 for none, unread; a POST's body read up to
  // max_json_body.
  boost::asio::awaitable<Answer> JsonRequest(boost::beast::tcp_stream& stream,
                                             boost::beast::flat_buffer& buffer,
                                             HeaderParser& header, const Target& target,
                                             const std::string& target_text,
                                             boost::beast::http::verb method, bool announced);
  // Writes the answer (with `head` only its head); with the body unread
  // and the connection ending, drains what the client still sends. Whether
  // the connection goes on.
  boost::asio::awaitable<bool> Write(boost::beast::tcp_stream& stream, StringResponse& res,
                                     bool unread_body, bool head);
  // The router's answer, with an exception that escapes it answered 500
  // with an error id that kickoffd's log line also has.
  StringResponse Respond(const ApiRouter& router, boost::beast::http::verb method,
                         const std::string& target_text, const std::string& body_text,
                         unsigned version, bool keep);
  // Whether the request is one of the long reads that SetReader moves.
  bool IsLongRead(boost::beast::http::verb method, const Target& target) const;
  // A long read's answer, made on a reader thread with a coordinator of its
  // own (the coroutine runs there: see JsonRequest).
  boost::asio::awaitable<StringResponse> ReadElsewhere(boost::beast::http::verb method,
                                                       std::string target_text, unsigned version,
                                                       bool keep);
  std::string NextErrorId();

  boost::asio::io_context& io_;
  Coordinator& coordinator_;
  std::string token_;
  Clock clock_;
  HttpLimits limits_;
  ApiRouter router_;
  UiRouter ui_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer reap_timer_;
  uint16_t port_ = 0;
  bool stopping_ = false;
  std::atomic<uint64_t> errors_ = 0;  // requests answered 500 since start (both threads)
  uint64_t accept_failures_ = 0;      // accepts failed in a row
  // Where refused bodies are drained, for every connection (the I/O thread's
  // alone; what it holds is never read).
  std::vector<char> discard_ = std::vector<char>(1 << 16);
  BatchReporter reporter_;
  ReaderFactory open_reader_;
  std::mutex idle_readers_mu_;
  std::vector<std::unique_ptr<Coordinator>> idle_readers_;  // opened, not in use
  // Last: it goes first, joining its threads while the rest is still here.
  std::unique_ptr<boost::asio::thread_pool> readers_;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_HTTP_SERVER_H_
