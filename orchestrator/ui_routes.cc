#include "orchestrator/ui_routes.h"

#include "core/messages.h"
#include "core/secret.h"
#include "core/utf8.h"
#include "orchestrator/ui_assets.h"

namespace kickoff::orchestrator {
namespace {

// Pages load kickoffd's own scripts and styles and read its API, nothing
// else; no page may be framed. Chart.js sets inline styles on its canvas.
constexpr std::string_view kPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
    "img-src 'self' data:; connect-src 'self'; base-uri 'none'; form-action 'self'; "
    "frame-ancestors 'none'";

UiResponse WithPolicy(UiResponse r) {
  r.headers.emplace_back("Content-Security-Policy", std::string(kPolicy));
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  r.headers.emplace_back("Referrer-Policy", "no-referrer");
  if (r.status != 200 || r.content_type.starts_with("text/html")) {
    r.headers.emplace_back("Cache-Control", "no-store");
  }
  return r;
}

std::string EscapeHtml(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A page of its own, for when there is no dashboard to show.
UiResponse MessagePage(int status, std::string_view title, std::string_view html) {
  UiResponse r;
  r.status = status;
  r.body = "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>kickoff: " +
           EscapeHtml(title) +
           "</title><link rel=\"icon\" href=\"data:,\"><link rel=\"stylesheet\" "
           "href=\"/ui/assets/style.css\"></head>\n<body class=\"message\"><main><h1>" +
           EscapeHtml(title) + "</h1>\n" + std::string(html) + "\n</main></body></html>\n";
  return WithPolicy(std::move(r));
}

constexpr std::string_view kHowToLogIn =
    "<p>On a machine that can reach kickoffd with its token, run</p>\n"
    "<pre>kickoff ui</pre>\n"
    "<p>and open the address it prints. It works once and for five minutes; the session it "
    "opens lasts until 12 hours after its last use, or until kickoffd restarts.</p>\n"
    "<p>(<code>kickoff ui</code> finds kickoffd as the other commands do: "
    "<code>KICKOFF_URL</code> and <code>KICKOFF_TOKEN_FILE</code>, or the address file of "
    "<code>--data DIR</code>.)</p>";

UiResponse LoginRequired() {
  return MessagePage(401, "Log in to the kickoff dashboard", kHowToLogIn);
}

UiResponse Redirect(std::string_view location) {
  UiResponse r;
  r.status = 303;
  r.headers.emplace_back("Location", std::string(location));
  return WithPolicy(std::move(r));
}

// Whether a path's segments fit a pattern's: ":id" a positive number,
// ":name" anything.
bool Fits(const std::vector<std::string_view>& pattern, const std::vector<std::string>& seg) {
  if (pattern.size() != seg.size()) {
    return false;
  }
  for (size_t i = 0; i < seg.size(); ++i) {
    const std::optional<int64_t> id = pattern[i] == ":id" ? ToInt(seg[i]) : std::nullopt;
    if (pattern[i] == ":id" ? !id || *id <= 0 : pattern[i] != ":name" && pattern[i] != seg[i]) {
      return false;
    }
  }
  return true;
}

}  // namespace

struct UiRouter::Route {
  std::string_view method;
  std::vector<std::string_view> pattern;
  UiResponse (UiRouter::*handle)(const UiRequest&);
};

const std::vector<UiRouter::Route>& UiRouter::Table() {
  static const std::vector<Route> table = {
      {"POST", {"v1", "ui", "codes"}, &UiRouter::Code},
      {"GET", {"ui", "login"}, &UiRouter::Login},
      {"POST", {"ui", "logout"}, &UiRouter::Logout},
      {"GET", {"ui", "assets", ":name"}, &UiRouter::Asset},
      {"GET", {"ui"}, &UiRouter::Page},
      {"GET", {"ui", "batches", ":id"}, &UiRouter::Page},
      {"GET", {"ui", "matches", ":id"}, &UiRouter::Page},
  };
  return table;
}

bool UiRouter::Handles(const Target& t) {
  const auto& seg = t.segments;
  return (!seg.empty() && seg[0] == "ui") ||
         (seg.size() == 3 && seg[0] == "v1" && seg[1] == "ui" && seg[2] == "codes");
}

bool UiRouter::TakesBody(std::string_view method, const Target& t) {
  return method == "POST" && t.segments.size() == 3 && t.segments[0] == "v1";
}

std::vector<std::string> UiRouter::Routes() {
  std::vector<std::string> out;
  for (const Route& route : Table()) {
    out.push_back(RouteLine(route.method, route.pattern));
  }
  return out;
}

UiResponse UiRouter::Handle(const UiRequest& r) {
  for (const Route& route : Table()) {
    if (route.method == r.method && Fits(route.pattern, r.target.segments)) {
      return (this->*route.handle)(r);
    }
  }
  if (r.target.segments[0] == "v1") {
    return MessagePage(405, "Method not allowed", "<p>POST /v1/ui/codes</p>");
  }
  return MessagePage(404, "Not found",
                     "<p>There is no such page. <a href=\"/ui/\">Batches</a></p>");
}

UiResponse UiRouter::Code(const UiRequest& r) {
  if (!r.bearer) {
    UiResponse no;
    no.status = 401;
    no.content_type = "application/json";
    no.body = DumpJson(ApiResponse::Error(401, "a bearer token is required").body);
    return WithPolicy(std::move(no));
  }
  UiResponse ok;
  ok.status = 201;
  ok.content_type = "application/json";
  ok.body = DumpJson(msg::UiCode{access_.IssueCode(r.now_ms), access_.code_seconds()}.ToJson());
  return WithPolicy(std::move(ok));
}

UiResponse UiRouter::Login(const UiRequest& r) {
  const std::optional<UiSession> s = access_.Redeem(r.target.Get("code").value_or(""), r.now_ms);
  if (!s) {
    return MessagePage(401, "This login link does not work",
                       "<p>It was used already, it is older than five minutes, or kickoffd "
                       "restarted since.</p>\n" +
                           std::string(kHowToLogIn));
  }
  UiResponse to = Redirect("/ui/");
  to.headers.emplace_back("Set-Cookie", access_.SessionCookie(*s));
  return to;
}

UiResponse UiRouter::Logout(const UiRequest& r) {
  const UiSession* s = SessionOf(r.cookie, r.now_ms);
  if (s == nullptr || !ConstantTimeEquals(r.csrf, s->csrf)) {
    return LoginRequired();
  }
  access_.End(s->id);
  UiResponse to = Redirect("/ui/");
  to.headers.emplace_back("Set-Cookie", access_.ExpiredSessionCookie());
  return to;
}

UiResponse UiRouter::Page(const UiRequest& r) {
  const UiSession* s = SessionOf(r.cookie, r.now_ms);
  if (s == nullptr) {
    return LoginRequired();
  }
  const UiAsset* shell = FindUiAsset("index.html");
  UiResponse page;
  page.body = std::string(shell->body);
  const std::string marker = "{{CSRF}}";
  if (size_t at = page.body.find(marker); at != std::string::npos) {
    page.body.replace(at, marker.size(), s->csrf);  // hex: nothing to escape
  }
  return WithPolicy(std::move(page));
}

UiResponse UiRouter::Asset(const UiRequest& r) {
  const UiAsset* a = FindUiAsset(r.target.segments[2]);
  if (a == nullptr || r.target.segments[2] == "index.html") {
    return MessagePage(404, "Not found", "<p>No such file.</p>");
  }
  UiResponse res;
  res.content_type = std::string(a->content_type);
  res.headers.emplace_back("ETag", a->etag);
  res.headers.emplace_back("Cache-Control", "no-cache");
  if (r.if_none_match == a->etag) {
    res.status = 304;
  } else {
    res.body = std::string(a->body);
  }
  return WithPolicy(std::move(res));
}

const UiSession* UiRouter::SessionOf(std::string_view cookie, int64_t now_ms) {
  const std::optional<std::string> id = CookieValue(cookie, kUiSessionCookie);
  return id ? access_.Find(*id, now_ms) : nullptr;
}

Status UiRouter::AllowsApi(std::string_view method, const Target& target, std::string_view cookie,
                           std::string_view csrf, int64_t now_ms) {
  if (cookie.empty()) {
    return Status::PermissionDenied("a bearer token is required");
  }
  const UiSession* s = SessionOf(cookie, now_ms);
  if (s == nullptr) {
    return Status::PermissionDenied(
        "the dashboard's session has ended: run kickoff ui for a new login link");
  }
  if (method == "GET") {
    return Status::Ok();
  }
  const auto& seg = target.segments;
  const bool action = method == "POST" && seg.size() == 4 && seg[0] == "v1" &&
                      seg[1] == "batches" && (seg[3] == "cancel" || seg[3] == "retry");
  if (!action) {
    return Status::PermissionDenied("the dashboard's session may not " + std::string(method) +
                                    " this; it takes the bearer token");
  }
  if (!ConstantTimeEquals(csrf, s->csrf)) {
    return Status::PermissionDenied(std::string("an action needs the session's ") +
                                    std::string(kUiCsrfHeader) + " header");
  }
  return Status::Ok();
}

}  // namespace kickoff::orchestrator
