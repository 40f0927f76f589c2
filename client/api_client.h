// ApiClient: a synchronous HTTP/1.1 client of kickoffd's API (Boost.Beast),
// for the CLI, the worker and tests. Keeps one connection open and
// reconnects once when it was dropped. Not thread-safe: one per thread.
//
// Non-2xx answers become a Status: 400 InvalidArgument, 401
// PermissionDenied, 404 NotFound, 409 FailedPrecondition, 410 Cancelled,
// 413 ResourceExhausted, 5xx Unavailable/Internal, with the server's detail
// as message; a coordinator that cannot be reached is Unavailable.
#ifndef KICKOFF_CLIENT_API_CLIENT_H_
#define KICKOFF_CLIENT_API_CLIENT_H_

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/status.h"

namespace kickoff::client {

struct Endpoint {
  std::string host = "127.0.0.1";
  uint16_t port = 7700;
  std::string token;
  // How long one step of a call (connecting, sending the request or a chunk
  // of an upload, reading the reply or a chunk of a download) may take.
  std::chrono::seconds timeout{60};

  // "http://HOST:PORT", "HOST:PORT", "http://HOST" or "HOST" (port 7700),
  // read with Boost.URL; HOST a name, an IPv4 address or a bracketed IPv6
  // one, and a trailing "/" allowed. InvalidArgument, naming the URL and
  // what is wrong, for anything this client cannot honour rather than
  // dropping it: another scheme (https too: the client has no TLS; put a
  // proxy's plain side in front), a user or password, a path (the API is at
  // the coordinator's root: no base path), a query or fragment, a percent
  // escape in the host, a port that is not 1 to 65535.
  static Result<Endpoint> Parse(const std::string& url);
  std::string ToString() const;
};

struct HttpReply {
  int status = 0;
  std::string body;
};

class ApiClient {
 public:
  explicit ApiClient(Endpoint endpoint);
  ~ApiClient();
  ApiClient(const ApiClient&) = delete;
  ApiClient& operator=(const ApiClient&) = delete;

  // method "GET"/"POST"/..., target "/v1/...". The raw reply, any status.
  Result<HttpReply> Raw(const std::string& method, const std::string& target,
                        const std::string& body = "", bool with_token = true);
  // A JSON call: the parsed body of a 2xx reply, else the Status for it.
  Result<nlohmann::json> Call(const std::string& method, const std::string& target,
                              const std::optional<nlohmann::json>& body = std::nullopt);
  // PUT the file's bytes from `offset` on to target (streamed): to its end,
  // or to `end` (a file that may grow past it).
  Result<nlohmann::json> Upload(const std::string& target, const std::string& path,
                                uint64_t offset = 0, std::optional<uint64_t> end = std::nullopt);
  // GET target into path (streamed; written to path.part, then renamed).
  Status Download(const std::string& target, const std::string& path);

  const Endpoint& endpoint() const { return endpoint_; }

 private:
  struct Impl;
  Endpoint endpoint_;
  std::unique_ptr<Impl> impl_;
};

// StatusCode for an HTTP status (2xx: kOk).
StatusCode StatusForHttp(int status);

// "%XX"-escapes everything but RFC 3986's unreserved characters (Boost.URL's
// encode), for a path segment or a query value alike: a '+' goes as "%2B",
// a space as "%20", never '+'.
std::string UrlEncode(const std::string& s);

}  // namespace kickoff::client

#endif  // KICKOFF_CLIENT_API_CLIENT_H_
