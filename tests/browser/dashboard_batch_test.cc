// Batch pages beyond the fixture's: a sequential test's report and LLR, a
// failed task retried from the page, Table 2 and the learning curves of a
// batch that trained models, the results table of a large batch drawn about
// the view. Label `browser`.
#include <chrono>

#include "tests/browser/dashboard_fixture.h"
#include "tests/support/stored_match.h"
#include "tests/support/subprocess.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// A batch with a sequential test, its matches completed here as a worker
// would (the candidate wins each 3-0): the page has the test's report as
// `kickoff report sprt` prints it and plots its LLR against the bounds.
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
  // Until the test decides: the rest are not needed.
  Result<int> played = CompleteMatches(api, 60, [](const msg::LeasedTask& t) {
    const bool candidate_left = t.payload["match"]["left"] == "Cyrus2018";
    msg::MatchResult r;
    r.left_score = candidate_left ? 3 : 0;
    r.right_score = candidate_left ? 0 : 3;
    return msg::Completion{t.attempt_id, true, "", {}, r.ToJson(), {}};
  });
  ASSERT_TRUE(played.ok()) << played.status().ToString();
  const json status = cluster_->Show(batch);
  ASSERT_EQ(status["sequential"]["verdict"], "H1") << status.dump();
  LogIn();
  Open("/ui/batches/" + std::to_string(batch));
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('[data-kind=sprt] pre')").ok())
      << Problems(*browser_);
  EXPECT_EQ(Eval("document.querySelector('[data-kind=sprt] pre').textContent"),
            Kickoff({"report", "sprt", std::to_string(batch)}));  // H1: exit 0
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('[data-plot=llr] canvas')").ok());
  EXPECT_EQ(Eval(PlotDrawn("llr")), true);
  EXPECT_EQ(Eval("document.querySelector('[data-field=not_needed]').textContent"),
            std::to_string(status["matches"]["not_needed"].get<int64_t>()));
  Shot("batch-sequential");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// A match that failed on its only attempt: the page offers retry, asks
// first, and queues it again.
TEST_F(DashboardTest, RetryingABatchAsksFirstAndQueuesItsFailedTasksAgain) {
  json spec = OneMatchSpec();
  spec["limits"] = {{"attempts", 1}};
  const int64_t batch = cluster_->SubmitSpec(spec);
  client::HttpCoordinator api(cluster_->endpoint());
  Result<int> failed = CompleteMatches(api, 1, [](const msg::LeasedTask& t) {
    return msg::Completion{t.attempt_id, false, "rcssserver exited with status 1", {}, {}, {}};
  });
  ASSERT_TRUE(failed.ok()) << failed.status().ToString();
  ASSERT_EQ(cluster_->Show(batch)["tasks"]["match"]["failed"], 1) << cluster_->Show(batch).dump();
  LogIn();
  Open("/ui/batches/" + std::to_string(batch));
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelector('#outcome-counts') && "
                            "!document.querySelector('#retry').disabled")
                  .ok())
      << Problems(*browser_);
  EXPECT_THAT(
      Eval("document.querySelector('#outcome-reasons')?.textContent ?? ''").get<std::string>(),
      HasSubstr("rcssserver exited with status 1"));
  // Saying no leaves it failed.
  Eval("document.querySelector('#retry').click()");
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#confirm-no')").ok());
  EXPECT_THAT(Eval("document.querySelector('.dialog p').textContent").get<std::string>(),
              HasSubstr("failed tasks again"));
  Eval("document.querySelector('#confirm-no').click()");
  EXPECT_EQ(cluster_->Show(batch)["tasks"]["match"]["failed"], 1);
  // Yes queues it again, and the page says so.
  Eval("document.querySelector('#retry').click()");
  ASSERT_TRUE(browser_->WaitFor("document.querySelector('#confirm-yes')").ok());
  Eval("document.querySelector('#confirm-yes').click()");
  ASSERT_TRUE(
      browser_->WaitFor("document.querySelector('#action-note').textContent.includes('queued')")
          .ok());
  EXPECT_EQ(Eval("document.querySelector('#action-note').textContent"),
            "1 failed task queued again");
  EXPECT_EQ(cluster_->Show(batch)["tasks"]["match"]["queued"], 1);
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelector('[data-field=state]')?.textContent === "
                            "'running' && document.querySelector('#retry').disabled")
                  .ok());
  Shot("batch-retried");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// A batch that trained models, played and trained by a real worker: Table 2
// as `kickoff report table2` prints it, and each model's learning curve
// drawn with the API's numbers for every epoch.
TEST_F(DashboardTest, ABatchThatTrainedModelsShowsTable2AndTheirLearningCurves) {
  const json spec = {
      {"name", "trained"},
      {"server", {{"profile", "minisim"}, {"options", {{"server::half_time", 300}}}}},
      {"seed", 9},
      {"matchups",
       {{{"left", "Helios2017"}, {"right", "Gliders2016"}, {"rounds", 2}, {"swap_sides", true}}}},
      {"extract", {{"teams", {"Helios2017"}}, {"levels", {"low", "high"}}}},
      {"train",
       {{"teams", {"Helios2017"}}, {"levels", {"low", "high"}}, {"hidden", {16}}, {"epochs", 6}}}};
  const int64_t batch = cluster_->SubmitSpec(spec);
  cluster_->StartWorker("trainer", 2);
  ASSERT_TRUE(cluster_->WaitFinished(batch, 300s)) << cluster_->Show(batch).dump();
  ASSERT_EQ(cluster_->Show(batch)["tasks"]["train"]["done"], 2) << cluster_->Show(batch).dump();
  const json models = cluster_->Get("/v1/models?batch=" + std::to_string(batch) + "&curves=1");
  ASSERT_EQ(models["models"].size(), 2u) << models.dump();
  LogIn();
  Open("/ui/batches/" + std::to_string(batch));
  ASSERT_TRUE(browser_
                  ->WaitFor("document.querySelector('[data-kind=table2] pre') && "
                            "document.querySelectorAll('[data-plot^=curve-] canvas').length "
                            "=== 2")
                  .ok())
      << Problems(*browser_);
  EXPECT_EQ(Eval("document.querySelector('[data-kind=table2] pre').textContent"),
            Kickoff({"report", "table2", "--batch", std::to_string(batch)}));
  for (const json& m : models["models"]) {
    const std::string key = "curve-" + std::to_string(m["task"].get<int64_t>());
    const json& curve = m["metrics"]["curve"];
    ASSERT_EQ(curve.size(), 6u) << m.dump();
    EXPECT_EQ(Eval(PlotDrawn(key)), true) << key;
    // What the chart holds, series by series, against the API's epochs.
    const json drawn = Eval(
        "(() => { const c = Chart.getChart(document.querySelector("
        "'[data-plot=\"" +
        key +
        "\"] canvas')); return {epochs: "
        "c.data.labels, series: c.data.datasets.map(d => d.data)}; })()");
    json epochs = json::array(), series = json::array();
    for (const char* field :
         {"train_loss", "validation_loss", "validation_top1", "validation_top2"}) {
      json s = json::array();
      for (const json& e : curve) {
        s.push_back(e[field]);
      }
      series.push_back(s);
    }
    for (const json& e : curve) {
      epochs.push_back(e["epoch"]);
    }
    EXPECT_EQ(drawn["epochs"], epochs) << key;
    EXPECT_EQ(drawn["series"], series) << key;
  }
  Shot("batch-trained");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

// A batch of 1,200 matches: the table draws only the rows about the view
// (ui/table.js), stands as tall as all of them, and scrolling or sorting
// brings any row in: the last by number at the bottom, and the largest
// score difference first once sorted descending.
TEST_F(DashboardTest, ALargeBatchsTableDrawsTheRowsInViewAndScrollsToAnyOther) {
  const int64_t batch = cluster_->Submit(600, 3, json::object(), 1);  // both sides: 1,200
  client::HttpCoordinator api(cluster_->endpoint());
  int k = 0;
  Result<int> played = CompleteMatches(api, 1200, [&](const msg::LeasedTask& t) {
    msg::MatchResult r;
    r.left_score = k % 5;
    r.right_score = (k * 7) % 4;
    ++k;
    return msg::Completion{t.attempt_id, true, "", {}, r.ToJson(), {}};
  });
  ASSERT_TRUE(played.ok()) << played.status().ToString();
  const json results = cluster_->Results(batch);
  const size_t n = results["matches"].size();
  ASSERT_EQ(n, 1200u);
  int64_t last_index = 0, best = INT64_MIN;
  for (const json& m : results["matches"]) {
    last_index = std::max(last_index, m["index"].get<int64_t>());
    best = std::max(best, m["left_score"].get<int64_t>() - m["right_score"].get<int64_t>());
  }
  LogIn();
  Open("/ui/batches/" + std::to_string(batch));
  ASSERT_TRUE(
      browser_->WaitFor("document.querySelector('#results-table tbody tr[data-task]')").ok())
      << Problems(*browser_);
  EXPECT_EQ(Eval("document.querySelector('#results p.muted').textContent"),
            "1200 matches; click a column to sort");
  const std::string drawn =
      "document.querySelectorAll('#results-table tbody tr[data-task]').length";
  const json rows = Eval(drawn);
  EXPECT_GT(rows.get<int>(), 50);
  EXPECT_LT(rows.get<int>(), 600);
  // As tall as every row.
  EXPECT_EQ(Eval("(() => { const b = document.querySelector('#results-table tbody'); const h = "
                 "b.querySelector('tr[data-task]').getBoundingClientRect().height; return "
                 "Math.abs(b.getBoundingClientRect().height - 1200 * h) < h; })()"),
            true);
  const std::string last_row =
      "(() => { const r = document.querySelectorAll('#results-table tbody tr[data-task]'); return "
      "r[r.length - 1].children[0].textContent; })()";
  const std::string bottom = "window.scrollTo(0, document.documentElement.scrollHeight)";
  Eval(bottom);
  ASSERT_TRUE(browser_->WaitFor(last_row + " === '" + std::to_string(last_index) + "'").ok())
      << Eval(last_row).dump();
  EXPECT_LT(Eval(drawn).get<int>(), 600);
  // Sorted by score, largest difference first: the top row has it.
  Eval("window.scrollTo(0, 0)");
  Eval("document.querySelector('#results-table th[data-col=\"2\"]').click()");
  Eval("document.querySelector('#results-table th[data-col=\"2\"]').click()");
  EXPECT_EQ(Eval("document.querySelector('#results-table th[data-col=\"2\"]').ariaSort"),
            "descending");
  const json first = Eval(
      "(() => { const t = document.querySelector('#results-table tbody tr[data-task]')"
      ".children[2].textContent.split(' : '); return Number(t[0]) - Number(t[1]); })()");
  EXPECT_EQ(first, best);
  Shot("batch-large");
  EXPECT_TRUE(browser_->problems().empty()) << Problems(*browser_);
}

}  // namespace
}  // namespace kickoff::testing
