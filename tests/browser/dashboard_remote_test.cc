// The dashboard on an address other than loopback: kickoffd on one host
// (a network namespace, listening on 10.231.0.1 with a token file), the
// browser on another (tests/support/netns.h), so that every request crosses
// the link. The same rules as on loopback: nothing without a session, a
// one-time login link from `kickoff ui`, an HttpOnly cookie that only reads
// and, with the CSRF header, cancels or retries; the code not in the log.
// Label `browser`. Skips, saying why, where namespaces cannot be made.
#include <iostream>
#include <memory>

#include "tests/browser/dashboard_fixture.h"
#include "tests/support/netns.h"
#include "tests/support/subprocess.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

class RemoteDashboardTest : public DashboardTest {
 protected:
  void SetUp() override {
    if (!hosts_.ok()) {
      std::cout << "remote dashboard: cannot make network namespaces here: " << hosts_.why()
                << std::endl;
      GTEST_SKIP() << "cannot make network namespaces here: " << hosts_.why();
    }
    {
      InNetns on_coordinator_host(hosts_.coordinator_host());
      ASSERT_TRUE(on_coordinator_host.ok());
      StartCluster({}, {}, kCoordinatorAddress);
    }
    // From here on this thread, the browser and the commands the test runs
    // are on the other host.
    on_browser_host_ = std::make_unique<InNetns>(hosts_.worker_host());
    ASSERT_TRUE(on_browser_host_->ok());
    StartBrowser();
  }
  void TearDown() override {
    browser_.reset();
    on_browser_host_.reset();
  }

  TwoHosts hosts_;
  std::unique_ptr<InNetns> on_browser_host_;  // after hosts_: it goes first
};

TEST_F(RemoteDashboardTest, OnAnotherHostsAddressTheDashboardKeepsTheSameRules) {
  const std::string base = "http://" + std::string(kCoordinatorAddress) + ":";
  ASSERT_THAT(cluster_->url(), ::testing::StartsWith(base));
  // Without a session: every page says how to log in, the API says 401.
  for (const std::string page : {"/ui/", "/ui/batches/1", "/ui/matches/1"}) {
    Open(page);
    EXPECT_THAT(Eval("document.body.innerText").get<std::string>(), HasSubstr("kickoff ui"))
        << page;
  }
  EXPECT_EQ(Eval("fetch('/v1/batches').then(r => r.status)"), 401);
  browser_->ClearProblems();  // the 401s were the point

  // The link `kickoff ui` prints names kickoffd's address; it works once.
  const std::string url = LoginUrl();
  EXPECT_THAT(url, ::testing::StartsWith(cluster_->url() + "/ui/login?code="));
  ASSERT_TRUE(browser_->Navigate(url).ok());
  ASSERT_TRUE(browser_->WaitFor("location.pathname === '/ui/'").ok()) << Problems(*browser_);
  EXPECT_EQ(Eval("location.search"), "");
  EXPECT_EQ(Eval("document.cookie"), "");  // HttpOnly
  EXPECT_EQ(Eval("fetch('/v1/batches/" + std::to_string(batch_) +
                 "').then(r => r.json()).then(b => b.state)"),
            "finished");
  // The batch list has the API's numbers.
  const json b = cluster_->Get("/v1/batches")["batches"][0];
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#batches tbody tr[data-batch]')").ok());
  EXPECT_EQ(Eval("document.querySelector('#batches tbody tr[data-batch=\"" +
                 std::to_string(batch_) + "\"] [data-field=progress]').textContent"),
            std::to_string(b["matches_done"].get<int64_t>()) + " / " +
                std::to_string(b["matches_planned"].get<int64_t>()));
  Shot("remote-batches");

  // An action: refused without the CSRF header, done with it; the cookie
  // cannot get a login code (those need the token).
  const int64_t queued = cluster_->Submit(2, 3);
  const std::string cancel =
      "fetch('/v1/batches/" + std::to_string(queued) + "/cancel', {method: 'POST', body: '{}'";
  const std::string csrf =
      "headers: {'X-Kickoff-CSRF': document.querySelector('meta[name=kickoff-csrf]').content}";
  EXPECT_EQ(Eval(cancel + "}).then(r => r.status)"), 401);
  EXPECT_EQ(
      Eval("fetch('/v1/ui/codes', {method: 'POST', body: '{}', " + csrf + "}).then(r => r.status)"),
      401);
  EXPECT_EQ(cluster_->Show(queued)["state"], "running");
  EXPECT_EQ(Eval(cancel + ", " + csrf + "}).then(r => r.status)"), 200);
  EXPECT_EQ(cluster_->Show(queued)["state"], "cancelled");
  browser_->ClearProblems();  // the refusals were the point

  // The link again: refused.
  ASSERT_TRUE(browser_->Navigate(url).ok());
  EXPECT_THAT(Eval("document.body.innerText").get<std::string>(), HasSubstr("kickoff ui"));
  browser_->ClearProblems();
  const std::string code = url.substr(url.find("code=") + 5);
  EXPECT_EQ(ReadFile(cluster_->dir().File("kickoffd.err")).find(code), std::string::npos);
}

}  // namespace
}  // namespace kickoff::testing
