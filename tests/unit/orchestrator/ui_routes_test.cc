// UiAccess and UiRouter without sockets: codes that work once and expire,
// sessions that end, what a session may ask of the API, what is logged.
#include "orchestrator/ui_routes.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/messages.h"

namespace kickoff::orchestrator {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string HeaderOf(const UiResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k == name) {
      return v;
    }
  }
  return "";
}

TEST(UiAccessTest, ACodeWorksOnceAndNotAfterFiveMinutes) {
  UiAccess a;
  const std::string code = a.IssueCode(1000);
  EXPECT_EQ(code.size(), 32u);
  std::optional<UiSession> s = a.Redeem(code, 2000);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->id.size(), 32u);
  EXPECT_NE(s->id, s->csrf);
  EXPECT_FALSE(a.Redeem(code, 2000).has_value());  // used

  const std::string late = a.IssueCode(10'000);
  EXPECT_FALSE(a.Redeem(late, 10'000 + 5 * 60 * 1000 + 1).has_value());
  EXPECT_FALSE(a.Redeem("", 0).has_value());
}

TEST(UiAccessTest, ASessionEndsTwelveHoursAfterItsLastUseOrAtLogout) {
  UiAccess a;
  const UiSession s = *a.Redeem(a.IssueCode(0), 0);
  const int64_t hour = 3600 * 1000;
  ASSERT_NE(a.Find(s.id, 11 * hour), nullptr);
  ASSERT_NE(a.Find(s.id, 22 * hour), nullptr);  // renewed at 11 h
  EXPECT_EQ(a.Find(s.id, 34 * hour + 1), nullptr);
  const UiSession t = *a.Redeem(a.IssueCode(0), 0);
  a.End(t.id);
  EXPECT_EQ(a.Find(t.id, 1), nullptr);
}

TEST(UiAccessTest, CodesAndSessionsAreBounded) {
  UiAccess a({.max_codes = 2, .max_sessions = 2});
  const std::string first = a.IssueCode(1);
  a.IssueCode(2);
  a.IssueCode(3);
  EXPECT_FALSE(a.Redeem(first, 4).has_value());  // the oldest went
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(a.Redeem(a.IssueCode(10 + i), 10 + i).has_value());
  }
  EXPECT_EQ(a.sessions(), 2u);
}

TEST(UiAccessTest, CookiesAreReadAndCodesNeverLogged) {
  EXPECT_EQ(CookieValue("a=1; kickoff_session=abc; b=2", "kickoff_session"), "abc");
  EXPECT_EQ(CookieValue("xkickoff_session=abc", "kickoff_session"), std::nullopt);
  EXPECT_EQ(CookieValue("", "kickoff_session"), std::nullopt);
  EXPECT_EQ(RedactTarget("/ui/login?code=0123&x=1"), "/ui/login?code=REDACTED&x=1");
  EXPECT_EQ(RedactTarget("/v1/batches?label=code"), "/v1/batches?label=code");
  EXPECT_EQ(RedactTarget("/ui/login?a=b&code=9"), "/ui/login?a=b&code=REDACTED");
  EXPECT_EQ(RedactTarget("/ui/"), "/ui/");
}

class UiRouterTest : public ::testing::Test {
 protected:
  UiResponse Get(const std::string& target, const std::string& cookie = "",
                 const std::string& method = "GET", bool bearer = false,
                 const std::string& csrf = "") {
    const Target t = *ParseTarget(target);
    return router_.Handle(UiRequest{.method = method,
                                    .target = t,
                                    .cookie = cookie,
                                    .csrf = csrf,
                                    .if_none_match = "",
                                    .bearer = bearer,
                                    .now_ms = now_});
  }
  // Logs in: the cookie header a browser would send next.
  std::string LogIn() {
    UiResponse code = Get("/v1/ui/codes", "", "POST", true);
    EXPECT_EQ(code.status, 201);
    Result<msg::UiCode> c = msg::UiCode::FromJson(nlohmann::json::parse(code.body), "the code");
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    UiResponse login = Get("/ui/login?code=" + c->code);
    EXPECT_EQ(login.status, 303);
    EXPECT_EQ(HeaderOf(login, "Location"), "/ui/");
    const std::string set = HeaderOf(login, "Set-Cookie");
    EXPECT_THAT(set, HasSubstr("HttpOnly"));
    EXPECT_THAT(set, HasSubstr("SameSite=Strict"));
    return set.substr(0, set.find(';'));
  }
  std::string CsrfOf(const UiResponse& page) {
    const std::string marker = "name=\"kickoff-csrf\" content=\"";
    const size_t at = page.body.find(marker);
    return at == std::string::npos ? "" : page.body.substr(at + marker.size(), 32);
  }

  UiRouter router_;
  int64_t now_ = 1'000'000;
};

TEST_F(UiRouterTest, PagesNeedASessionAndCarryItsCsrfToken) {
  for (const std::string page : {"/ui/", "/ui/batches/3", "/ui/matches/9"}) {
    UiResponse r = Get(page);
    EXPECT_EQ(r.status, 401) << page;
    EXPECT_THAT(r.body, HasSubstr("kickoff ui"));
    EXPECT_EQ(HeaderOf(r, "Cache-Control"), "no-store");
  }
  EXPECT_EQ(Get("/v1/ui/codes", "", "POST", false).status, 401);  // no token, no code
  const std::string cookie = LogIn();
  UiResponse page = Get("/ui/batches/3", cookie);
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(CsrfOf(page).size(), 32u);
  EXPECT_THAT(HeaderOf(page, "Content-Security-Policy"), HasSubstr("script-src 'self'"));
  EXPECT_EQ(Get("/ui/batches/x", cookie).status, 404);
  EXPECT_EQ(Get("/ui/nothing", cookie).status, 404);
}

TEST_F(UiRouterTest, AssetsAreServedWithAnETagAndChartJsIsAmongThem) {
  UiResponse js = Get("/ui/assets/app.js");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.content_type, "text/javascript; charset=utf-8");
  const std::string etag = HeaderOf(js, "ETag");
  ASSERT_FALSE(etag.empty());
  const Target t = *ParseTarget("/ui/assets/app.js");
  UiResponse again = router_.Handle(UiRequest{.method = "GET",
                                              .target = t,
                                              .cookie = "",
                                              .csrf = "",
                                              .if_none_match = etag,
                                              .bearer = false,
                                              .now_ms = now_});
  EXPECT_EQ(again.status, 304);
  EXPECT_TRUE(again.body.empty());
  UiResponse chart = Get("/ui/assets/chart.min.js");
  EXPECT_EQ(chart.status, 200);
  EXPECT_THAT(chart.body.substr(0, 200), HasSubstr("Chart.js v3.9"));
  EXPECT_EQ(Get("/ui/assets/index.html").status, 404);  // only as a page, with its token
  EXPECT_EQ(Get("/ui/assets/../app.js").status, 404);
}

TEST_F(UiRouterTest, ASessionReadsTheApiAndActsOnlyWithItsCsrfToken) {
  const Target list = *ParseTarget("/v1/batches");
  const Target cancel = *ParseTarget("/v1/batches/4/cancel");
  const Target lease = *ParseTarget("/v1/lease");
  EXPECT_EQ(router_.AllowsApi("GET", list, "", "", now_).code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(router_.AllowsApi("GET", list, "kickoff_session=nope", "", now_).code(),
            StatusCode::kPermissionDenied);
  const std::string cookie = LogIn();
  const std::string csrf = CsrfOf(Get("/ui/", cookie));
  EXPECT_TRUE(router_.AllowsApi("GET", list, cookie, "", now_).ok());
  Status no_csrf = router_.AllowsApi("POST", cancel, cookie, "", now_);
  EXPECT_THAT(no_csrf.message(), HasSubstr("X-Kickoff-CSRF"));
  EXPECT_FALSE(router_.AllowsApi("POST", cancel, cookie, std::string(32, '0'), now_).ok());
  EXPECT_TRUE(router_.AllowsApi("POST", cancel, cookie, csrf, now_).ok());
  EXPECT_FALSE(router_.AllowsApi("POST", lease, cookie, csrf, now_).ok());
  EXPECT_FALSE(
      router_.AllowsApi("PUT", *ParseTarget("/v1/tasks/1/artifacts/x"), cookie, csrf, now_).ok());

  // Logging out needs the token too, and ends the session.
  EXPECT_EQ(Get("/ui/logout", cookie, "POST").status, 401);
  UiResponse out = Get("/ui/logout", cookie, "POST", false, csrf);
  EXPECT_EQ(out.status, 303);
  EXPECT_THAT(HeaderOf(out, "Set-Cookie"), HasSubstr("Max-Age=0"));
  EXPECT_FALSE(router_.AllowsApi("GET", list, cookie, "", now_).ok());
}

TEST(UiAccessTest, TheSessionCookieIsSecureWhenKickoffdIsBehindTls) {
  const UiSession s{"id", "csrf", 0};
  EXPECT_THAT(UiAccess().SessionCookie(s), Not(HasSubstr("Secure")));
  EXPECT_THAT(UiAccess().ExpiredSessionCookie(), Not(HasSubstr("Secure")));
  const UiAccess tls({.secure_cookie = true});
  EXPECT_EQ(tls.SessionCookie(s), "kickoff_session=id; Path=/; HttpOnly; SameSite=Strict; Secure");
  EXPECT_THAT(tls.ExpiredSessionCookie(), HasSubstr("Max-Age=0; Secure"));
}

TEST(UiRouterTableTest, EveryRouteIsInTheTableAndAnswersByIt) {
  const std::vector<std::string> routes = UiRouter::Routes();
  EXPECT_THAT(routes, ::testing::Contains("GET /ui/batches/:id"));
  EXPECT_THAT(routes, ::testing::Contains("POST /ui/logout"));
  UiRouter router;
  for (const std::string& route : routes) {
    const std::string method = route.substr(0, route.find(' '));
    std::string path = route.substr(route.find(' ') + 1);
    for (const auto& [from, to] : {std::pair{":id", "7"}, std::pair{":name", "app.js"}}) {
      if (size_t at = path.find(from); at != std::string::npos) {
        path.replace(at, std::string(from).size(), to);
      }
    }
    const Target t = *ParseTarget(path);
    EXPECT_TRUE(UiRouter::Handles(t)) << route;
    const UiResponse r = router.Handle(UiRequest{.method = method,
                                                 .target = t,
                                                 .cookie = "",
                                                 .csrf = "",
                                                 .if_none_match = "",
                                                 .bearer = true,
                                                 .now_ms = 0});
    EXPECT_NE(r.status, 404) << route;
    EXPECT_NE(r.status, 405) << route;
  }
}

}  // namespace
}  // namespace kickoff::orchestrator
