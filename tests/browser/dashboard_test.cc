// The dashboard (/ui/) in a real browser: headless Chromium
// (tests/support/browser.h) against a kickoffd process with a finished
// minisim batch. Each page is checked against the API's numbers, read from
// the DOM, with no console error or failed request; screenshots of each
// page go to build/test-results/browser/. Label `browser`.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include "analysis/rcg_reader.h"
#include "client/coordinator_api.h"
#include "core/messages.h"
#include "tests/support/browser.h"
#include "tests/support/cluster.h"
#include "tests/support/stored_match.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// What the C++ reader finds at every `step`-th show of a log: time, play
// mode, score, ball, players on the pitch per side.
json CppSamples(const std::string& path, size_t step) {
  struct Sampler : analysis::RcgHandler {
    size_t step = 1, shows = 0;
    std::string mode = "before_kick_off";
    int ls = 0, rs = 0;
    json out = json::array();
    void OnPlayMode(int, std::string_view m) override { mode = std::string(m); }
    void OnTeam(const analysis::RcgTeam& t) override {
      ls = t.left_score;
      rs = t.right_score;
    }
    void OnShow(const analysis::RcgShow& show) override {
      if (shows++ % step != 0) {
        return;
      }
      int on[2] = {0, 0};
      for (size_t i = 0; i < show.players.size(); ++i) {
        on[i < 11 ? 0 : 1] += show.players[i].present() ? 1 : 0;
      }
      out.push_back(json::array({show.time, mode, ls, rs, show.ball_x, show.ball_y, on[0], on[1]}));
    }
  } sampler;
  sampler.step = step;
  EXPECT_TRUE(analysis::ReadRcg(path, sampler).ok());
  return sampler.out;
}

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
    Subprocess& worker = cluster_->StartWorker("w", 2);
    ASSERT_TRUE(cluster_->WaitFinished(batch_, 120s)) << cluster_->Show(batch_).dump();
    // No worker from here on: batches submitted by the tests stay queued.
    worker.Signal(SIGTERM);
    ASSERT_TRUE(worker.Wait(30s).has_value());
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

  // A match of a new batch whose log is `log`.
  Result<int64_t> StoreLoggedMatch(const std::string& log) {
    const int64_t batch = cluster_->SubmitSpec(OneMatchSpec());
    client::HttpCoordinator api(cluster_->endpoint());
    return StoreLog(api, batch, log);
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
  CommandOutput table3 = RunCommand(
      {BinaryPath("kickoff"), "report", "table3", "--batch", std::to_string(batch_)},
      {{"KICKOFF_URL", cluster_->url()}, {"KICKOFF_TOKEN_FILE", cluster_->token_file()}});
  ASSERT_EQ(table3.code, 0) << table3.err;
  EXPECT_EQ(Eval("document.querySelector('[data-kind=table3] pre').textContent"), table3.out);
  // The plots are drawn: their canvases have pixels that are not blank.
  for (const std::string plot : {"goal-difference", "win-rate"}) {
    EXPECT_EQ(Eval("(() => { const c = document.querySelector('[data-plot=\"" + plot +
                   "\"] canvas'); if (!c) return false; const d = c.getContext('2d')"
                   ".getImageData(0, 0, c.width, c.height).data; return d.some((v, i) => i % 4 "
                   "=== 3 && v > 0); })()"),
              true)
        << plot;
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

TEST_F(DashboardTest, TheReplayOfARealMatchShowsTheLogsScoreAtACycleAndMovesWhenPlayed) {
  const std::string log = SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
  if (!std::filesystem::exists(log)) {
    GTEST_SKIP() << "no real logs at " << log;
  }
  Result<int64_t> stored = StoreLoggedMatch(log);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  LogIn();
  // The moment to open at, and what the C++ reader says the log has there.
  const json samples = CppSamples(log, 1);
  const json* at = nullptr;
  for (const json& f : samples) {
    if (f[0] >= 3844) {
      at = &f;
      break;
    }
  }
  ASSERT_NE(at, nullptr);
  ASSERT_TRUE(
      browser_->Navigate(cluster_->url() + "/ui/matches/" + std::to_string(*stored) + "#t=3844")
          .ok());
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelector('#replay-cycle')?.textContent === 'cycle " +
                            std::to_string((*at)[0].get<int>()) + "'")
                  .ok())
      << Eval("document.querySelector('#replay-cycle')?.textContent").dump() << Problems(*browser_);
  EXPECT_EQ(Eval("document.querySelector('#replay-score').textContent"),
            "LEFT " + std::to_string((*at)[2].get<int>()) + " : " +
                std::to_string((*at)[3].get<int>()) + " RIGHT");
  EXPECT_EQ(Eval("document.querySelector('#replay-mode').textContent"), (*at)[1]);
  Shot("replay-real");

  // Played, it moves: the cycle goes on and the picture changes.
  const std::string pixels =
      "(() => { const c = document.querySelector('#replay-canvas'); const d = "
      "c.getContext('2d').getImageData(0, 0, c.width, c.height).data; let h = 0; for (let i = 0; i "
      "< d.length; i += 97) h = (h * 31 + d[i]) | 0; return h; })()";
  const json before = Eval(pixels);
  ASSERT_TRUE(browser_->PressKey(" ").ok());
  ASSERT_TRUE(browser_
                  ->WaitFor("window.kickoffReplay.log.frames[Math.floor(window.kickoffReplay"
                            ".pos)].time >= " +
                            std::to_string((*at)[0].get<int>() + 10))
                  .ok());
  EXPECT_NE(Eval(pixels), before);
  ASSERT_TRUE(browser_->PressKey(" ").ok());  // pause
  // The address keeps the moment.
  EXPECT_THAT(Eval("location.hash").get<std::string>(), ::testing::StartsWith("#t="));
  // A step with the arrow key moves one show on.
  const json pos = Eval("Math.floor(window.kickoffReplay.pos)");
  ASSERT_TRUE(browser_->PressKey("ArrowRight").ok());
  EXPECT_EQ(Eval("Math.floor(window.kickoffReplay.pos)"), pos.get<int>() + 1);
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// The reader in JavaScript against the C++ one on ../shared/data's real
// logs (rcssserver 19, v6; rcssserver 15, v5): the same time, play mode,
// score, ball and players on the pitch at every 25th show.
TEST_F(DashboardTest, TheJavaScriptReaderAgreesWithTheCppReaderOnTheRealLogs) {
  LogIn();
  int read = 0;
  for (const std::string name : {"20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz",
                                 "20190314135110-CYRUS_0-vs-HELIOS2018_1.rcg.gz"}) {
    const std::string log = SharedData(name);
    if (!std::filesystem::exists(log)) {
      continue;
    }
    Result<int64_t> stored = StoreLoggedMatch(log);
    ASSERT_TRUE(stored.ok()) << stored.status().ToString();
    const json js = Eval(
        "import('/ui/assets/rcg.js').then(m => m.readRcg('/v1/tasks/" + std::to_string(*stored) +
        "/artifacts/game.rcg.gz')).then(log => log.frames.filter((f, i) => i % 25 === 0).map(f => "
        "[f.time, f.mode, f.ls, f.rs, f.ball[0], f.ball[1], [...f.states.slice(0, 11)].filter(s "
        "=> s & 1).length, [...f.states.slice(11)].filter(s => s & 1).length]))");
    const json cpp = CppSamples(log, 25);
    ASSERT_EQ(js.size(), cpp.size()) << name;
    for (size_t i = 0; i < cpp.size(); ++i) {
      ASSERT_EQ(js[i], cpp[i]) << name << " sample " << i;
    }
    ++read;
  }
  if (read == 0) {
    GTEST_SKIP() << "no real logs in ../shared/data";
  }
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// A batch with a sequential test, its matches completed here as a worker
// would (the candidate wins each 3-0): the page has the test's report as
// `kickoff report sprt` prints it and plots its LLR against the bounds;
// retry asks first and says what it queued.
TEST_F(DashboardTest, ASequentialBatchShowsItsTestsReportAndLlrPlot) {
  const json spec = {
      {"name", "sprt-page"},
      {"server", {{"profile", "minisim"}}},
      {"matchups",
       {{{"left", "Cyrus2018"}, {"right", "Cyrus2017"}, {"rounds", 30}, {"swap_sides", true}}}},
      {"sequential",
       {{"test", "head_to_head"},
        {"candidate", "Cyrus2018"},
        {"baseline", "Cyrus2017"},
        {"elo0", 0},
        {"elo1", 100}}}};
  const int64_t batch = cluster_->SubmitSpec(spec);
  client::HttpCoordinator api(cluster_->endpoint());
  for (int i = 0; i < 60; ++i) {
    Result<msg::LeaseReply> lease = api.Lease(msg::LeaseRequest{"fixture", {TaskKind::kMatch}, 1});
    ASSERT_TRUE(lease.ok()) << lease.status().ToString();
    if (lease->tasks.empty()) {
      break;  // the test decided: the rest are not needed
    }
    const msg::LeasedTask& t = lease->tasks[0];
    const bool candidate_left = t.payload["match"]["left"] == "Cyrus2018";
    msg::MatchResult r;
    r.left_score = candidate_left ? 3 : 0;
    r.right_score = candidate_left ? 0 : 3;
    ASSERT_TRUE(
        api.Complete(t.id, msg::Completion{t.attempt_id, true, "", {}, r.ToJson(), {}}).ok());
  }
  const json status = cluster_->Show(batch);
  ASSERT_EQ(status["sequential"]["verdict"], "H1") << status.dump();
  LogIn();
  ASSERT_TRUE(browser_->Navigate(cluster_->url() + "/ui/batches/" + std::to_string(batch)).ok());
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('[data-kind=sprt] pre')").ok())
      << Problems(*browser_);
  CommandOutput sprt = RunCommand(
      {BinaryPath("kickoff"), "report", "sprt", std::to_string(batch)},
      {{"KICKOFF_URL", cluster_->url()}, {"KICKOFF_TOKEN_FILE", cluster_->token_file()}});
  EXPECT_EQ(sprt.code, 0) << sprt.err;  // H1
  EXPECT_EQ(Eval("document.querySelector('[data-kind=sprt] pre').textContent"), sprt.out);
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('[data-plot=llr] canvas')").ok());
  EXPECT_EQ(Eval("(() => { const c = document.querySelector('[data-plot=llr] canvas'); const d = "
                 "c.getContext('2d').getImageData(0, 0, c.width, c.height).data; return d.some((v, "
                 "i) => i % 4 === 3 && v > 0); })()"),
            true);
  EXPECT_EQ(Eval("document.querySelector('[data-field=not_needed]').textContent"),
            std::to_string(status["matches"]["not_needed"].get<int64_t>()));
  Shot("batch-sequential");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

}  // namespace
}  // namespace kickoff::testing
