// The JSON routes of kickoffd's API as a table (method, path pattern,
// handler) over the Coordinator, without sockets: HttpServer reads a
// request, asks ApiRouter::Handle for the answer and writes it; artifact
// uploads and downloads, which stream, are HttpServer's own. Tests call
// Handle() directly (api_routes_test.cc).
//
// A pattern's ":batch" and ":task" segments are ids (an id that is not a
// number is 404 "no batch X"); a request whose method and path match no
// route is 404 "no route METHOD TARGET". A POST route takes a JSON body; a
// GET route takes none (HttpServer refuses one unread, and answers HEAD of
// every GET route itself). To add a route: a row in ApiRouter's
// constructor, a Coordinator method behind it, and its target in
// client/routes.h.
#ifndef KICKOFF_ORCHESTRATOR_API_ROUTES_H_
#define KICKOFF_ORCHESTRATOR_API_ROUTES_H_

#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/status.h"
#include "orchestrator/coordinator.h"

namespace kickoff::orchestrator {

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
// An origin-form target ("/a/b?k=v", RFC 9112), read with Boost.URL: the
// path's segments percent-decoded, empty ones dropped ("/v1//batches/" is
// /v1/batches), a '+' kept as a plus; the query's parameters decoded as a
// form sends them ('+' a space). An encoded '/' stays inside its segment,
// for the route to refuse (artifact names do). InvalidArgument, naming the
// target and what is wrong, for anything else: a '%' without two hex
// digits after it, a byte a target may not hold, an absolute URL or "*",
// an encoded NUL anywhere, a query parameter given twice.
Result<Target> ParseTarget(std::string_view target);

// A decimal int64, the whole of s.
std::optional<int64_t> ToInt(std::string_view s);

// The HTTP status for a Status code.
int HttpStatusFor(StatusCode code);

// "METHOD /seg/:id/...": a route of a route table, as Routes() lists them.
std::string RouteLine(std::string_view method, const std::vector<std::string_view>& pattern);

// An answer: JSON, or text of a content type (the metrics).
struct ApiResponse {
  int status = 200;
  nlohmann::json body = nlohmann::json::object();
  std::optional<std::string> text;
  std::string content_type = "application/json";

  static ApiResponse Json(int status, nlohmann::json body);
  // {"error": CODE, "detail": "..."}
  static ApiResponse Error(int status, const std::string& detail);
  static ApiResponse From(const Status& s);
  static ApiResponse From(const Result<nlohmann::json>& r, int ok_status = 200);
};

// The reports of a batch (GET /v1/batches/B/report): built below the
// orchestrator (reports/batch_reports.h), handed in by whoever starts kickoffd
// (report_source.h: ReportBatch).
using BatchReporter =
    std::function<Result<nlohmann::json>(Coordinator&, int64_t batch, int64_t now_ms)>;

class ApiRouter {
 public:
  explicit ApiRouter(Coordinator& coordinator);
  // Without one, the report route answers 404.
  void SetReporter(BatchReporter reporter) { reporter_ = std::move(reporter); }

  // The answer to a request with at most a JSON body: 400 a body that is not
  // JSON, or a body on anything but a POST.
  ApiResponse Handle(std::string_view method, std::string_view target_text,
                     std::string_view body_text, int64_t now_ms) const;
  // Before a body is read: nullopt when no route has this method and path
  // (Handle answers 404 without looking at a body), else whether the route
  // takes a body.
  std::optional<bool> TakesBody(std::string_view method, const Target& target) const;
  // Every route as "METHOD /pattern/:with/:ids", in the table's order.
  std::vector<std::string> Routes() const;

 private:
  struct Request {
    const Target& target;
    const nlohmann::json& body;
    int64_t now_ms;
    int64_t id;  // the pattern's :batch or :task, when it has one
  };
  using Handler = std::function<ApiResponse(const Request&)>;
  struct Route {
    std::string_view method;
    std::vector<std::string_view> pattern;
    Handler handle;
  };
  void Add(std::string_view method, std::vector<std::string_view> pattern, Handler handle);
  // The route of this method and path with its id; nullptr when there is
  // none, with `bad_id` set when the path names an id that is not one.
  const Route* Find(std::string_view method, const std::vector<std::string>& seg, int64_t* id,
                    std::optional<ApiResponse>* bad_id) const;
  void AddWorkerRoutes();

  Coordinator& c_;
  BatchReporter reporter_;
  std::vector<Route> routes_;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_API_ROUTES_H_
