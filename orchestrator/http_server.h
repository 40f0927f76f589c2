// HttpServer: kickoffd's HTTP/1.1 API on Boost.Beast (C++20 coroutines on
// one io_context thread): versioned routes under /v1/, JSON bodies, bearer
// token authentication on everything but /v1/health, errors as
// {"error": CODE, "detail": "..."}, artifact uploads streamed to disk with
// their size and sha256 checked, downloads streamed from disk.
//
// Status codes: 400 bad input (the detail names the JSON pointer), 401 no or
// wrong token, 404 unknown route or object, 409 stale attempt, 410 a task of a
// cancelled batch, 413 body too large, 500 anything else (with an error_id that
// kickoffd's log line also has).
#ifndef KICKOFF_ORCHESTRATOR_HTTP_SERVER_H_
#define KICKOFF_ORCHESTRATOR_HTTP_SERVER_H_

#include <boost/asio.hpp>
#include <boost/beast/http.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "orchestrator/coordinator.h"

namespace kickoff::orchestrator {

struct HttpLimits {
  size_t max_json_body = 1 << 20;  // 1 MiB
  std::chrono::seconds idle_timeout{120};
};

// A request target split into path segments and decoded query parameters.
struct Target {
  std::vector<std::string> segments;
  std::map<std::string, std::string> query;

  // A query parameter's value; nullopt when it is not there.
  std::optional<std::string> Get(const std::string& name) const {
    auto it = query.find(name);
    return it == query.end() ? std::nullopt : std::optional<std::string>(it->second);
  }
};
Target ParseTarget(std::string_view target);

// Compares without leaking where the first difference is.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

// The HTTP status for a Status code.
int HttpStatusFor(StatusCode code);

class HttpServer {
 public:
  using Clock = std::function<int64_t()>;  // Unix milliseconds

  HttpServer(boost::asio::io_context& io, Coordinator& coordinator, std::string token, Clock clock,
             HttpLimits limits = {});

  // Binds address:port (port 0 picks one). InvalidArgument for a bad address,
  // Unavailable when the port is taken.
  Status Listen(const std::string& address, uint16_t port);
  uint16_t port() const { return port_; }
  // Starts accepting and the lease reaper (every second).
  void Start();
  // Stops accepting; open connections end after their current request.
  void Stop();

 private:
  boost::asio::awaitable<void> AcceptLoop();
  boost::asio::awaitable<void> Session(boost::asio::ip::tcp::socket socket);
  boost::asio::awaitable<void> ReapLoop();
  using StringResponse = boost::beast::http::response<boost::beast::http::string_body>;
  // The JSON routes (everything but artifact uploads and downloads).
  StringResponse Route(boost::beast::http::verb method, const std::string& target_text,
                       const Target& target, const std::string& body_text, unsigned version,
                       bool keep);
  // Route, with an exception that escapes it answered 500 with an error id
  // that kickoffd's log line also has.
  StringResponse Respond(boost::beast::http::verb method, const std::string& target_text,
                         const Target& target, const std::string& body_text, unsigned version,
                         bool keep);
  std::string NextErrorId();

  boost::asio::io_context& io_;
  Coordinator& coordinator_;
  std::string token_;
  Clock clock_;
  HttpLimits limits_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer reap_timer_;
  uint16_t port_ = 0;
  bool stopping_ = false;
  uint64_t errors_ = 0;           // requests answered 500 since start
  uint64_t accept_failures_ = 0;  // accepts failed in a row
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_HTTP_SERVER_H_
