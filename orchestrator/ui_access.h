// UiAccess: who may open kickoffd's dashboard (/ui/). Pure: it is handed
// `now` and holds its codes and sessions in memory (a restart of kickoffd
// logs everyone out). Not thread-safe; HttpServer keeps it on its I/O thread.
//
//   1. A holder of the bearer token asks for a one-time code
//      (POST /v1/ui/codes, `kickoff ui`). A code lives 5 minutes.
//   2. GET /ui/login?code=C redeems it once: the code is forgotten and a
//      session begins. Its id goes in an HttpOnly, SameSite=Strict cookie
//      (Secure when kickoffd is behind a TLS proxy: secure_cookie);
//      its CSRF token is written into each page the session loads.
//   3. The cookie then authenticates the dashboard's pages and its reading
//      of the API; a state-changing request (cancel, retry, logout) also
//      needs the session's CSRF token in the X-Kickoff-CSRF header.
//   A session ends 12 hours after its last request, or at logout.
//
// Codes, session ids and CSRF tokens are 128-bit random hex (core/secret.h).
// The token and codes never appear in kickoffd's log: RedactTarget() blanks
// a code in any request target before it is logged.
#ifndef KICKOFF_ORCHESTRATOR_UI_ACCESS_H_
#define KICKOFF_ORCHESTRATOR_UI_ACCESS_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace kickoff::orchestrator {

inline constexpr std::string_view kUiSessionCookie = "kickoff_session";
inline constexpr std::string_view kUiCsrfHeader = "X-Kickoff-CSRF";

struct UiAccessOptions {
  int64_t code_ms = 5 * 60 * 1000;
  int64_t session_idle_ms = 12 * 3600 * 1000;
  size_t max_codes = 64;      // the oldest goes when a new one would pass it
  size_t max_sessions = 256;  // the least recently used goes
  // The browser reaches kickoffd through a TLS proxy (kickoffd
  // --behind-tls): the session cookie is Secure, sent over https only.
  bool secure_cookie = false;
};

struct UiSession {
  std::string id;
  std::string csrf;
  int64_t last_used_ms = 0;
};

class UiAccess {
 public:
  explicit UiAccess(UiAccessOptions options = {}) : options_(options) {}

  // A fresh one-time code.
  std::string IssueCode(int64_t now_ms);
  int64_t code_seconds() const { return options_.code_ms / 1000; }
  // Redeems a code: a new session, or nullopt for a code that is unknown,
  // used or expired. A code works once either way.
  std::optional<UiSession> Redeem(std::string_view code, int64_t now_ms);
  // The live session with this id, its idle time renewed; nullptr if none.
  const UiSession* Find(std::string_view session_id, int64_t now_ms);
  void End(std::string_view session_id);

  size_t sessions() const { return sessions_.size(); }
  // The Set-Cookie value that starts session s, and the one that ends a
  // session: HttpOnly, SameSite=Strict, Path=/, and Secure with
  // secure_cookie.
  std::string SessionCookie(const UiSession& s) const;
  std::string ExpiredSessionCookie() const;

 private:
  void DropExpired(int64_t now_ms);

  UiAccessOptions options_;
  std::map<std::string, int64_t, std::less<>> codes_;  // code -> issued at
  std::map<std::string, UiSession, std::less<>> sessions_;
};

// The value of cookie `name` in a Cookie header ("a=1; b=2"); nullopt when
// it is not there.
std::optional<std::string> CookieValue(std::string_view header, std::string_view name);

// A request target as it may be logged: the value of a `code` parameter
// replaced by "REDACTED".
std::string RedactTarget(std::string_view target);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_UI_ACCESS_H_
