#include "orchestrator/api_routes.h"

#include <boost/url/parse.hpp>
#include <cctype>
#include <charconv>

#include "core/printable.h"
#include "core/strict_json.h"

namespace kickoff::orchestrator {
namespace {

using nlohmann::json;

// Where a '%' of the target is not followed by two hex digits, for the
// error of a target Boost.URL refused; npos when every escape is whole.
size_t BrokenEscape(std::string_view s) {
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && (i + 2 >= s.size() || !std::isxdigit(static_cast<unsigned char>(s[i + 1])) ||
                        !std::isxdigit(static_cast<unsigned char>(s[i + 2])))) {
      return i;
    }
  }
  return std::string_view::npos;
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

// "1,2,3" as ids; nullopt when one is not a number.
std::optional<std::vector<int64_t>> IdList(const std::string& list) {
  std::vector<int64_t> ids;
  for (size_t start = 0; start <= list.size();) {
    const size_t end = std::min(list.find(',', start), list.size());
    std::optional<int64_t> id = ToInt(list.substr(start, end - start));
    if (!id) {
      return std::nullopt;
    }
    ids.push_back(*id);
    start = end + 1;
  }
  return ids;
}

}  // namespace

std::optional<int64_t> ToInt(std::string_view s) {
  int64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) {
    return std::nullopt;
  }
  return v;
}

Result<Target> ParseTarget(std::string_view target) {
  namespace urls = boost::urls;
  auto bad = [&](const std::string& why) {
    return Status::InvalidArgument("request target \"" + Printable(target) + "\": " + why);
  };
  const urls::result<urls::url_view> u = urls::parse_origin_form(target);
  if (!u) {
    const size_t at = BrokenEscape(target);
    return bad(at != std::string_view::npos
                   ? "a '%' not followed by two hex digits at byte " + std::to_string(at)
                   : "not a path with an optional query (" + u.error().message() + ")");
  }
  Target t;
  for (std::string seg : u->segments()) {  // decoded; '+' is a plus
    if (seg.find('\0') != std::string::npos) {
      return bad("an encoded NUL in a path segment");
    }
    if (!seg.empty()) {
      t.segments.push_back(std::move(seg));
    }
  }
  // The query as a form sends it: '+' is a space there.
  for (const urls::param& p : u->params(urls::encoding_opts(/*space_as_plus=*/true))) {
    if (p.key.find('\0') != std::string::npos || p.value.find('\0') != std::string::npos) {
      return bad("an encoded NUL in the query");
    }
    if (p.key.empty() && !p.has_value) {
      continue;  // "?&a=1": nothing between the separators
    }
    if (!t.query.emplace(p.key, p.value).second) {
      return bad("query parameter \"" + Printable(p.key) + "\" given twice");
    }
  }
  return t;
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

ApiResponse ApiResponse::Json(int status, json body) {
  ApiResponse r;
  r.status = status;
  r.body = std::move(body);
  return r;
}

ApiResponse ApiResponse::Error(int status, const std::string& detail) {
  return Json(status, {{"error", std::string(ErrorCode(status))}, {"detail", detail}});
}

ApiResponse ApiResponse::From(const Status& s) {
  return Error(HttpStatusFor(s.code()), s.message());
}

ApiResponse ApiResponse::From(const Result<json>& r, int ok_status) {
  return r.ok() ? Json(ok_status, *r) : From(r.status());
}

void ApiRouter::Add(std::string_view method, std::vector<std::string_view> pattern,
                    Handler handle) {
  routes_.push_back({method, std::move(pattern), std::move(handle)});
}

ApiRouter::ApiRouter(Coordinator& coordinator) : c_(coordinator) {
  using R = const Request&;
  // With a shared artifact root, its id (DIR/.kickoff-root): a worker with
  // --artifact-root checks that it sees the same directory.
  Add("GET", {"v1", "health"}, [this](R) {
    json health = {{"ok", true}};
    if (const SharedRoot* root = c_.shared_root()) {
      health["artifact_root"] = root->id();
    }
    return ApiResponse::Json(200, health);
  });
  Add("GET", {"metrics"}, [this](R) {
    ApiResponse m;
    m.text = c_.Metrics();
    m.content_type = "text/plain; version=0.0.4";
    return m;
  });
  Add("POST", {"v1", "batches"},
      [this](R r) { return ApiResponse::From(c_.Submit(r.body, r.now_ms), 201); });
  Add("GET", {"v1", "batches"}, [this](R r) {
    const int64_t last = ToInt(r.target.Get("last").value_or("0")).value_or(0);
    return ApiResponse::From(c_.ListBatches(r.target.Get("label"), last, r.now_ms));
  });
  Add("GET", {"v1", "batches", ":batch"},
      [this](R r) { return ApiResponse::From(c_.ShowBatch(r.id, r.now_ms)); });
  Add("POST", {"v1", "batches", ":batch", "cancel"},
      [this](R r) { return ApiResponse::From(c_.Cancel(r.id, r.now_ms)); });
  Add("POST", {"v1", "batches", ":batch", "retry"},
      [this](R r) { return ApiResponse::From(c_.Retry(r.id, r.now_ms)); });
  Add("GET", {"v1", "batches", ":batch", "results"},
      [this](R r) { return ApiResponse::From(c_.Results(r.id, r.target.Get("brief") == "1")); });
  Add("GET", {"v1", "batches", ":batch", "report"}, [this](R r) {
    if (!reporter_) {
      return ApiResponse::Error(404, "this coordinator builds no reports");
    }
    return ApiResponse::From(reporter_(c_, r.id, r.now_ms));
  });
  Add("GET", {"v1", "tasks", ":task", "match"},
      [this](R r) { return ApiResponse::From(c_.Match(r.id)); });
  Add("GET", {"v1", "datasets"}, [this](R r) {
    const std::optional<std::string> text = r.target.Get("batch");
    const std::optional<int64_t> batch = text ? ToInt(*text) : std::nullopt;
    if (text && !batch) {
      return ApiResponse::Error(400, "batch: not a batch id: " + *text);
    }
    const bool shards = r.target.Get("shards") == "1";
    return ApiResponse::From(c_.Datasets(r.target.Get("team"), batch, shards));
  });
  Add("GET", {"v1", "models"}, [this](R r) {
    std::vector<int64_t> batches;
    if (std::optional<std::string> list = r.target.Get("batch")) {
      std::optional<std::vector<int64_t>> ids = IdList(*list);
      if (!ids) {
        return ApiResponse::Error(400, "batch: not a list of batch ids: " + *list);
      }
      batches = *ids;
    }
    const bool curves = r.target.Get("curves") == "1";
    return ApiResponse::From(c_.Models(r.target.Get("team"), batches, curves));
  });
  AddWorkerRoutes();
}

// The workers' routes: leases, heartbeats, uploads' state, completions.
void ApiRouter::AddWorkerRoutes() {
  using R = const Request&;
  Add("POST", {"v1", "lease"},
      [this](R r) { return ApiResponse::From(c_.Lease(r.body, r.now_ms)); });
  Add("POST", {"v1", "tasks", ":task", "heartbeat"}, [this](R r) {
    Status s = c_.Heartbeat(r.id, r.body, r.now_ms);
    return s.ok() ? ApiResponse::Json(200, msg::HeartbeatReply{c_.options().lease_ms}.ToJson())
                  : ApiResponse::From(s);
  });
  Add("POST", {"v1", "heartbeat"},
      [this](R r) { return ApiResponse::From(c_.HeartbeatAll(r.body, r.now_ms)); });
  Add("POST", {"v1", "tasks", ":task", "release"}, [this](R r) {
    Status s = c_.Release(r.id, r.body, r.now_ms);
    return s.ok() ? ApiResponse::Json(200, {{"ok", true}}) : ApiResponse::From(s);
  });
  Add("GET", {"v1", "tasks", ":task", "uploads", ":name"}, [this](R r) {
    const std::string attempt = r.target.Get("attempt_id").value_or("");
    Result<msg::UploadState> up = c_.staging().UploadState(r.id, attempt, r.target.segments[4]);
    return up.ok() ? ApiResponse::Json(200, up->ToJson()) : ApiResponse::From(up.status());
  });
  Add("POST", {"v1", "tasks", ":task", "complete"},
      [this](R r) { return ApiResponse::From(c_.Complete(r.id, r.body, r.now_ms)); });
}

ApiResponse ApiRouter::Handle(std::string_view method, std::string_view target_text,
                              std::string_view body_text, int64_t now_ms) const {
  if (!body_text.empty() && method != "POST") {
    return ApiResponse::Error(400, std::string(method) + " requests take no body");
  }
  json body = json::object();
  if (!body_text.empty()) {
    Result<json> j = ParseStrictJson(std::string(body_text), "body");
    if (!j.ok()) {
      return ApiResponse::From(j.status());
    }
    body = *std::move(j);
  }
  const Result<Target> target = ParseTarget(target_text);
  if (!target.ok()) {
    return ApiResponse::From(target.status());
  }
  int64_t id = 0;
  std::optional<ApiResponse> bad_id;  // the path names an id that is not one
  if (const Route* route = Find(method, target->segments, &id, &bad_id)) {
    return route->handle({*target, body, now_ms, id});
  }
  if (bad_id) {
    return *bad_id;
  }
  return ApiResponse::Error(404,
                            "no route " + std::string(method) + " " + std::string(target_text));
}

const ApiRouter::Route* ApiRouter::Find(std::string_view method,
                                        const std::vector<std::string>& seg, int64_t* id,
                                        std::optional<ApiResponse>* bad_id) const {
  for (const Route& route : routes_) {
    if (route.pattern.size() != seg.size()) {
      continue;
    }
    bool match = true;
    for (size_t i = 0; i < seg.size() && match; ++i) {
      const std::string_view p = route.pattern[i];
      if (p == ":batch" || p == ":task") {
        std::optional<int64_t> n = ToInt(seg[i]);
        if (!n) {
          *bad_id = ApiResponse::Error(404, "no " + std::string(p.substr(1)) + " " + seg[i]);
          match = false;
        }
        *id = n.value_or(0);
      } else if (p != ":name" && p != seg[i]) {
        match = false;
      }
    }
    if (match && route.method == method) {
      return &route;
    }
  }
  return nullptr;
}

std::optional<bool> ApiRouter::TakesBody(std::string_view method, const Target& target) const {
  int64_t id = 0;
  std::optional<ApiResponse> bad_id;
  const Route* route = Find(method, target.segments, &id, &bad_id);
  return route == nullptr ? std::nullopt : std::optional<bool>(route->method == "POST");
}

std::string RouteLine(std::string_view method, const std::vector<std::string_view>& pattern) {
  std::string line(method);
  line += " ";
  for (std::string_view p : pattern) {
    line += "/";
    line += p;
  }
  return line;
}

std::vector<std::string> ApiRouter::Routes() const {
  std::vector<std::string> out;
  for (const Route& route : routes_) {
    out.push_back(RouteLine(route.method, route.pattern));
  }
  return out;
}

}  // namespace kickoff::orchestrator
