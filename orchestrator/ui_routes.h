// UiRouter: the dashboard's routes, without sockets (HttpServer reads the
// request and writes what Handle() answers), and the rule for which API
// requests a dashboard session may make. Holds a UiAccess; on kickoffd's
// I/O thread only.
//
//   POST /v1/ui/codes          (bearer token) a one-time login code:
//                              msg::UiCode, 201
//   GET  /ui/login?code=C      redeems C: 303 to /ui/ with the session
//                              cookie; 401 a page saying how to log in
//   POST /ui/logout            (session + CSRF) ends the session: 303 to
//                              /ui/ with the cookie cleared
//   GET  /ui/, /ui/batches/B, /ui/matches/T
//                              (session) the dashboard's page, its CSRF
//                              token in <meta name="kickoff-csrf">; 401 a
//                              page saying how to log in without one
//   GET  /ui/assets/NAME       a script, style or Chart.js (no session
//                              needed: they hold no data), with an ETag
//
// Every answer carries a Content-Security-Policy that lets pages load only
// kickoffd's own scripts, styles and API. No route takes a body (HttpServer
// refuses one unread) but POST /v1/ui/codes, which `kickoff ui` sends {}
// and whose body is read only with the token and then ignored; HEAD of a
// GET route is answered by HttpServer.
#ifndef KICKOFF_ORCHESTRATOR_UI_ROUTES_H_
#define KICKOFF_ORCHESTRATOR_UI_ROUTES_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/status.h"
#include "orchestrator/api_routes.h"
#include "orchestrator/ui_access.h"

namespace kickoff::orchestrator {

struct UiRequest {
  std::string_view method;
  const Target& target;
  std::string_view cookie;         // the Cookie header, "" without one
  std::string_view csrf;           // the X-Kickoff-CSRF header
  std::string_view if_none_match;  // for the assets
  bool bearer = false;             // the request carried kickoffd's token
  int64_t now_ms = 0;
};

struct UiResponse {
  int status = 200;
  std::string content_type = "text/html; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

class UiRouter {
 public:
  explicit UiRouter(UiAccessOptions options = {}) : access_(options) {}

  // Whether the target is one of the routes above.
  static bool Handles(const Target& t);
  // Every route above as "METHOD /pattern" (":id" a positive number,
  // ":name" a file's name), in the order Handle tries them.
  static std::vector<std::string> Routes();
  // Whether the route may come with a body (POST /v1/ui/codes), and the
  // most of one that is read.
  static bool TakesBody(std::string_view method, const Target& t);
  static constexpr size_t kMaxBody = 1024;
  UiResponse Handle(const UiRequest& r);

  // For an API request without the token: Ok when the session's cookie
  // lets it through (any GET; POST /v1/batches/B/cancel and .../retry with
  // the session's CSRF token), else PermissionDenied saying why.
  Status AllowsApi(std::string_view method, const Target& target, std::string_view cookie,
                   std::string_view csrf, int64_t now_ms);

  UiAccess& access() { return access_; }

 private:
  struct Route;
  static const std::vector<Route>& Table();
  UiResponse Code(const UiRequest& r);
  UiResponse Login(const UiRequest& r);
  UiResponse Logout(const UiRequest& r);
  UiResponse Page(const UiRequest& r);
  UiResponse Asset(const UiRequest& r);
  const UiSession* SessionOf(std::string_view cookie, int64_t now_ms);

  UiAccess access_;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_UI_ROUTES_H_
