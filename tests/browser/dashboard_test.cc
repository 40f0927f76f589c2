// The dashboard (/ui/) in a real browser: headless Chromium
// (tests/support/browser.h) against a kickoffd process with a finished
// minisim batch. Each page is checked against the API's numbers, read from
// the DOM, with no console error or failed request; screenshots of each
// page go to build/test-results/browser/. Label `browser`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include "tests/support/browser.h"
#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

std::string Problems(const Browser& b) {
  std::string s;
  for (const std::string& p : b.problems()) {
    s += "\n  " + p;
  }
  return s;
}

// A kickoffd with one finished minisim batch (2 pairings, 2 rounds), and a
// browser.
class DashboardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cluster_ = std::make_unique<Cluster>(30);
    batch_ = cluster_->Submit(2, 3);
    cluster_->StartWorker("w", 2);
    ASSERT_TRUE(cluster_->WaitFinished(batch_, 120s)) << cluster_->Show(batch_).dump();
    Result<std::unique_ptr<Browser>> b = Browser::Launch(dir_.path());
    ASSERT_TRUE(b.ok()) << b.status().ToString();
    browser_ = std::move(b).value();
  }

  // A fresh one-time login address from `kickoff ui`.
  std::string LoginUrl() {
    CommandOutput ui = RunCommand(
        {BinaryPath("kickoff"), "ui"},
        {{"KICKOFF_URL", cluster_->url()}, {"KICKOFF_TOKEN_FILE", cluster_->token_file()}});
    EXPECT_EQ(ui.code, 0) << ui.err;
    std::string url = ui.out.substr(0, ui.out.find('\n'));
    return url;
  }

  void LogIn() {
    ASSERT_TRUE(browser_->Navigate(LoginUrl()).ok());
    ASSERT_TRUE(browser_->WaitFor("location.pathname === '/ui/'").ok());
  }

  std::string Shot(const std::string& name) {
    const std::string path = ScreenshotDir() + "/" + name + ".png";
    EXPECT_TRUE(browser_->Screenshot(path).ok());
    return path;
  }

  json Eval(const std::string& js) {
    Result<json> v = browser_->Evaluate(js);
    EXPECT_TRUE(v.ok()) << v.status().ToString();
    return v.ok() ? *v : json();
  }

  TempDir dir_;
  std::unique_ptr<Cluster> cluster_;
  int64_t batch_ = 0;
  std::unique_ptr<Browser> browser_;
};

TEST_F(DashboardTest, WithoutASessionEveryPageSaysHowToLogIn) {
  for (const std::string page : {"/ui/", "/ui/batches/1", "/ui/matches/1"}) {
    ASSERT_TRUE(browser_->Navigate(cluster_->url() + page).ok());
    EXPECT_THAT(Eval("document.body.innerText").get<std::string>(), HasSubstr("kickoff ui"))
        << page;
  }
  // The API does not answer the browser either.
  EXPECT_EQ(Eval("fetch('/v1/batches').then(r => r.status)"), 401);
  Shot("login-required");
  browser_->ClearProblems();  // the 401s were the point
}

TEST_F(DashboardTest, ALoginLinkWorksOnceAndLeavesAnHttpOnlySessionCookie) {
  const std::string url = LoginUrl();
  EXPECT_THAT(url, ::testing::StartsWith(cluster_->url() + "/ui/login?code="));
  ASSERT_TRUE(browser_->Navigate(url).ok());
  ASSERT_TRUE(browser_->WaitFor("location.pathname === '/ui/'").ok());
  EXPECT_EQ(Eval("location.search"), "");  // the code left the address bar
  EXPECT_EQ(Eval("document.cookie"), "");  // HttpOnly: the page's scripts cannot read it
  EXPECT_EQ(Eval("fetch('/v1/batches').then(r => r.status)"), 200);
  // An action without the CSRF header is refused even with the cookie.
  EXPECT_EQ(Eval("fetch('/v1/batches/1/cancel', {method: 'POST', body: '{}'}).then(r => r.status)"),
            401);
  // A worker's route is not the dashboard's to call.
  EXPECT_EQ(
      Eval("fetch('/v1/lease', {method: 'POST', body: '{}', headers: {'X-Kickoff-CSRF': "
           "document.querySelector('meta[name=kickoff-csrf]').content}}).then(r => r.status)"),
      401);
  EXPECT_EQ(Eval("fetch('/v1/batches/1').then(r => r.json()).then(b => b.state)"), "finished");
  browser_->ClearProblems();

  // The same link again: refused, and the page says how to get a new one.
  ASSERT_TRUE(browser_->Navigate(url).ok());
  EXPECT_THAT(Eval("document.body.innerText").get<std::string>(), HasSubstr("kickoff ui"));
  browser_->ClearProblems();

  // kickoffd's log never has the code.
  const std::string code = url.substr(url.find("code=") + 5);
  EXPECT_EQ(ReadFile(cluster_->dir().File("kickoffd.err")).find(code), std::string::npos);
}

TEST_F(DashboardTest, TheBatchListShowsTheApisNumbersLive) {
  LogIn();
  const json list = cluster_->Get("/v1/batches");
  const json& b = list["batches"][0];
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#batches tbody tr[data-batch]')").ok());
  const json row =
      Eval("(() => { const r = document.querySelector('#batches tbody tr[data-batch=\"" +
           std::to_string(batch_) +
           "\"]'); return r && {progress: r.querySelector('[data-field=progress]').textContent, "
           "failed: r.querySelector('[data-field=failed]').textContent, text: r.innerText}; })()");
  ASSERT_TRUE(row.is_object()) << row.dump();
  EXPECT_EQ(row["progress"], std::to_string(b["matches_done"].get<int64_t>()) + " / " +
                                 std::to_string(b["matches_planned"].get<int64_t>()));
  EXPECT_EQ(row["failed"], std::to_string(b["matches_failed"].get<int64_t>()));
  EXPECT_THAT(row["text"].get<std::string>(), HasSubstr("finished"));

  // A new batch appears without a reload.
  const int64_t second = cluster_->Submit(1, 3);
  EXPECT_TRUE(browser_
                  ->WaitFor("document.querySelector('#batches tbody tr[data-batch=\"" +
                            std::to_string(second) + "\"]')")
                  .ok());
  // Newest first.
  EXPECT_EQ(Eval("document.querySelector('#batches tbody tr').dataset.batch"),
            std::to_string(second));
  Shot("batches");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

}  // namespace
}  // namespace kickoff::testing
