#include "orchestrator/ui_access.h"

#include <algorithm>

#include "core/secret.h"

namespace kickoff::orchestrator {

std::string UiAccess::IssueCode(int64_t now_ms) {
  DropExpired(now_ms);
  while (codes_.size() >= options_.max_codes) {
    auto oldest = std::min_element(codes_.begin(), codes_.end(), [](const auto& a, const auto& b) {
      return a.second < b.second;
    });
    codes_.erase(oldest);
  }
  std::string code = RandomHex(16);
  codes_[code] = now_ms;
  return code;
}

std::optional<UiSession> UiAccess::Redeem(std::string_view code, int64_t now_ms) {
  DropExpired(now_ms);
  auto it = codes_.find(code);
  if (it == codes_.end()) {
    return std::nullopt;
  }
  codes_.erase(it);
  while (sessions_.size() >= options_.max_sessions) {
    auto lru = std::min_element(
        sessions_.begin(), sessions_.end(),
        [](const auto& a, const auto& b) { return a.second.last_used_ms < b.second.last_used_ms; });
    sessions_.erase(lru);
  }
  UiSession s{RandomHex(16), RandomHex(16), now_ms};
  sessions_[s.id] = s;
  return s;
}

const UiSession* UiAccess::Find(std::string_view session_id, int64_t now_ms) {
  auto it = sessions_.find(session_id);
  if (it == sessions_.end()) {
    return nullptr;
  }
  if (now_ms - it->second.last_used_ms > options_.session_idle_ms) {
    sessions_.erase(it);
    return nullptr;
  }
  it->second.last_used_ms = now_ms;
  return &it->second;
}

void UiAccess::End(std::string_view session_id) {
  auto it = sessions_.find(session_id);
  if (it != sessions_.end()) {
    sessions_.erase(it);
  }
}

void UiAccess::DropExpired(int64_t now_ms) {
  std::erase_if(codes_, [&](const auto& c) { return now_ms - c.second > options_.code_ms; });
  std::erase_if(sessions_, [&](const auto& s) {
    return now_ms - s.second.last_used_ms > options_.session_idle_ms;
  });
}

std::optional<std::string> CookieValue(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const size_t semi = header.find(';');
    std::string_view part = header.substr(0, semi);
    header = semi == std::string_view::npos ? std::string_view() : header.substr(semi + 1);
    while (!part.empty() && part.front() == ' ') {
      part.remove_prefix(1);
    }
    const size_t eq = part.find('=');
    if (eq != std::string_view::npos && part.substr(0, eq) == name) {
      return std::string(part.substr(eq + 1));
    }
  }
  return std::nullopt;
}

std::string UiAccess::SessionCookie(const UiSession& s) const {
  return std::string(kUiSessionCookie) + "=" + s.id + "; Path=/; HttpOnly; SameSite=Strict" +
         (options_.secure_cookie ? "; Secure" : "");
}

std::string UiAccess::ExpiredSessionCookie() const {
  return std::string(kUiSessionCookie) + "=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0" +
         (options_.secure_cookie ? "; Secure" : "");
}

std::string RedactTarget(std::string_view target) {
  const size_t q = target.find('?');
  if (q == std::string_view::npos) {
    return std::string(target);
  }
  std::string out(target.substr(0, q + 1));
  std::string_view rest = target.substr(q + 1);
  bool first = true;
  while (true) {
    const size_t amp = rest.find('&');
    const std::string_view param = rest.substr(0, amp);
    out += first ? "" : "&";
    first = false;
    const size_t eq = param.find('=');
    if (eq != std::string_view::npos && param.substr(0, eq) == "code") {
      out += "code=REDACTED";
    } else {
      out += param;
    }
    if (amp == std::string_view::npos) {
      break;
    }
    rest = rest.substr(amp + 1);
  }
  return out;
}

}  // namespace kickoff::orchestrator
