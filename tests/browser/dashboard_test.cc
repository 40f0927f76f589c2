// The dashboard (/ui/) in a real browser: headless Chromium
// (tests/support/browser.h) against a kickoffd process with a finished
// minisim batch. Each page is checked against the API's numbers, read from
// the DOM, with no console error or failed request; screenshots of each
// page go to build/test-results/browser/. Label `browser`.
//
// This file: logging in, the batch list, a batch's page, cancel, a match's
// page. dashboard_replay_test.cc: the replay and the log reader;
// dashboard_batch_test.cc: batches with a sequential test, retried tasks
// and trained models; dashboard_remote_test.cc: another host's address.
#include <chrono>

#include "cli/api_commands.h"
#include "tests/browser/dashboard_fixture.h"
#include "tests/support/subprocess.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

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

  // Filtered by label, typed in the filter: only the batch with it.
  Result<json> body = cli::BuildSubmitBody(cli::SubmitFlags{
      SourcePath("configs/matchups/demo.json"), SourcePath("configs/teams/minisim.json"),
      SourcePath("configs/servers/minisim.json"), "nightly"});
  ASSERT_TRUE(body.ok()) << body.status().ToString();
  Result<json> labelled = cluster_->Api().Call("POST", "/v1/batches", *body);
  ASSERT_TRUE(labelled.ok()) << labelled.status().ToString();
  const std::string id = std::to_string((*labelled)["id"].get<int64_t>());
  Eval(
      "document.querySelector('#label-filter').value = 'nightly'; "
      "document.querySelector('#label-filter').form.requestSubmit()");
  ASSERT_TRUE(
      browser_
          ->WaitFor("location.search === '?label=nightly' && "
                    "document.querySelectorAll('#batches tbody tr[data-batch]').length === 1")
          .ok())
      << Problems(*browser_);
  EXPECT_EQ(Eval("document.querySelector('#batches tbody tr').dataset.batch"), id);
  EXPECT_EQ(Eval("document.querySelector('#batch-count').textContent"), "1 batch labelled nightly");
  Shot("batches-labelled");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

TEST_F(DashboardTest, TheBatchPageShowsTheApisNumbersItsReportAndPlots) {
  LogIn();
  const json status = cluster_->Show(batch_);
  const json results = cluster_->Results(batch_);
  ASSERT_TRUE(browser_->Navigate(cluster_->url() + "/ui/batches/" + std::to_string(batch_)).ok());
  const size_t n = results["matches"].size();
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelectorAll('#results-table tbody tr').length === " +
                            std::to_string(n) + " && document.querySelector('[data-kind=table3]')")
                  .ok())
      << Problems(*browser_) << Eval("document.getElementById('live').title").dump();
  const json& m = status["matches"];
  EXPECT_EQ(Eval("document.querySelector('[data-field=done]').textContent"),
            std::to_string(m["done"].get<int64_t>()) + " / " +
                std::to_string(m["planned"].get<int64_t>()));
  EXPECT_EQ(Eval("document.querySelector('[data-field=state]').textContent"), "finished");
  // Outcome counts, as the results have them.
  std::map<std::string, int64_t> outcomes;
  for (const json& r : results["matches"]) {
    outcomes[r.value("outcome", r.value("state", ""))]++;
  }
  for (const auto& [outcome, count] : outcomes) {
    EXPECT_EQ(Eval("document.querySelector('#outcome-counts [data-outcome=" + outcome +
                   "]').textContent"),
              outcome + " " + std::to_string(count));
  }
  // Table 3 exactly as `kickoff report table3` prints it.
  EXPECT_EQ(Eval("document.querySelector('[data-kind=table3] pre').textContent"),
            Kickoff({"report", "table3", "--batch", std::to_string(batch_)}));
  // The plots are drawn: their canvases have pixels that are not blank.
  for (const std::string plot : {"goal-difference", "win-rate"}) {
    EXPECT_EQ(Eval(PlotDrawn(plot)), true) << plot;
  }
  // A row for each match, linked to its page; sorting by score puts the
  // largest left-minus-right difference last.
  const int64_t first_task = results["matches"][0]["task"].get<int64_t>();
  EXPECT_EQ(Eval("document.querySelector('#results-table tbody tr[data-task=\"" +
                 std::to_string(first_task) + "\"] a').getAttribute('href')"),
            "/ui/matches/" + std::to_string(first_task));
  Eval("document.querySelector('#results-table th[data-col=\"2\"]').click()");
  int64_t best = INT64_MIN;
  for (const json& r : results["matches"]) {
    if (r["left_score"].is_number()) {
      best = std::max(best, r["left_score"].get<int64_t>() - r["right_score"].get<int64_t>());
    }
  }
  const json last = Eval(
      "(() => { const rows = document.querySelectorAll('#results-table tbody tr'); const t = "
      "rows[rows.length - 1].children[2].textContent.split(' : '); return Number(t[0]) - "
      "Number(t[1]); })()");
  EXPECT_EQ(last, best);
  Shot("batch");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

TEST_F(DashboardTest, CancellingABatchAsksFirstAndThenCancelsIt) {
  LogIn();
  // A batch that runs long enough: many rounds, no worker for it yet.
  const int64_t running = cluster_->Submit(20, 3);
  ASSERT_TRUE(browser_->Navigate(cluster_->url() + "/ui/batches/" + std::to_string(running)).ok());
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelector('[data-field=state]')?.textContent === "
                            "'running' && !document.querySelector('#cancel').disabled")
                  .ok());
  // Saying no leaves it running.
  Eval("document.querySelector('#cancel').click()");
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#confirm-no')").ok());
  Shot("cancel-confirm");
  Eval("document.querySelector('#confirm-no').click()");
  EXPECT_EQ(cluster_->Show(running)["state"], "running");
  // Yes cancels it, and the page shows it.
  Eval("document.querySelector('#cancel').click()");
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#confirm-yes')").ok());
  Eval("document.querySelector('#confirm-yes').click()");
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelector('[data-field=state]')?.textContent === "
                            "'cancelled'")
                  .ok());
  EXPECT_EQ(cluster_->Show(running)["state"], "cancelled");
  EXPECT_THAT(Eval("document.querySelector('#action-note').textContent").get<std::string>(),
              HasSubstr("tasks cancelled"));
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

TEST_F(DashboardTest, TheMatchPageShowsItsResultProvenanceAndDownloads) {
  LogIn();
  const json row = cluster_->Results(batch_)["matches"][0];
  const std::string task = std::to_string(row["task"].get<int64_t>());
  ASSERT_TRUE(browser_->Navigate(cluster_->url() + "/ui/matches/" + task).ok());
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#artifacts tbody tr')").ok())
      << Problems(*browser_);
  EXPECT_EQ(Eval("document.querySelector('#match-score').textContent"),
            std::to_string(row["left_score"].get<int64_t>()) + " : " +
                std::to_string(row["right_score"].get<int64_t>()));
  EXPECT_EQ(Eval("document.querySelector('#match-outcome').textContent"), row["outcome"]);
  EXPECT_EQ(Eval("JSON.parse(document.querySelector('#provenance-json').textContent)"),
            row["provenance"]);
  // Every artifact is listed, and its link downloads its bytes.
  for (const json& a : row["artifacts"]) {
    const std::string name = a["name"].get<std::string>();
    EXPECT_EQ(
        Eval("(async () => { const a = [...document.querySelectorAll('#artifacts a')]"
             ".find(x => x.textContent === '" +
             name +
             "'); const r = await fetch(a.href); return (await r.arrayBuffer()).byteLength; })()"),
        a["size"])
        << name;
  }
  ASSERT_TRUE(browser_
                  ->WaitFor("window.kickoffReplay && window.kickoffReplay.log && "
                            "window.kickoffReplay.log.done")
                  .ok());
  Shot("match-minisim");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

}  // namespace
}  // namespace kickoff::testing
