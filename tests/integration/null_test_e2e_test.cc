// Null tests end to end on minisim, through `kickoff run`'s coordinator and
// worker: a sequential test's report says that its setup has no null test;
// the shipped A/A batch (Cyrus2017 against Cyrus2017.twin, "null_test"),
// shortened, ends with its report and its verdict as the exit code, its
// figures are those of its results; `kickoff report sprt` then names it as
// the null test of the baseline's setup, and the batch's dashboard page
// shows its report. Too few pairs give no verdict (exit
// 4, `run`'s too); a null test of two programs is refused before anything
// runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "client/api_client.h"
#include "tests/support/daemon.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Short matches whose answers always come in time (as the sequential A/A
// e2e test plays them), so that the processes play the seed's game.
json ShortServer() {
  return {{"profile", "minisim"},
          {"options",
           {{"server::half_time", 30},
            {"server::kick_off_wait", 50},
            {"minisim::synch_timeout_ms", 60000}}}};
}

class NullTestE2eTest : public ::testing::Test {
 protected:
  CommandOutput Kickoff(std::vector<std::string> args, std::chrono::seconds timeout = 60s) {
    args.insert(args.begin(), BinaryPath("kickoff"));
    return RunCommand(args, {}, timeout);
  }
  CommandOutput Run(const json& spec) {
    const std::string file = dir_.Write(spec["name"].get<std::string>() + ".json", spec.dump(2));
    return Kickoff({"run", file, "--teams", SourcePath("configs/teams/minisim.json"), "--server",
                    SourcePath("configs/servers/minisim.json"), "--workers", "2", "--data", data_},
                   300s);
  }
  CommandOutput Report(const std::string& kind, const std::string& batch,
                       const std::string& format = "text") {
    return Kickoff({"report", kind, batch, "--data", data_, "--format", format});
  }

  // The report's figures are its results': the first-listed team's share
  // of every match's points, and the left side's.
  void ExpectFiguresOfItsResults(const std::string& batch, int pairs) {
    CommandOutput results = Kickoff({"results", batch, "--data", data_, "--format", "json"});
    ASSERT_EQ(results.code, 0) << results.err;
    double first = 0, left = 0;
    int matches = 0;
    for (const json& m : json::parse(results.out)) {
      ASSERT_EQ(m["outcome"], "completed") << m.dump();
      const int l = m["left_score"], r = m["right_score"];
      const double left_points = l > r ? 1 : l == r ? 0.5 : 0;
      left += left_points;
      first += m["left"] == "Cyrus2017" ? left_points : 1 - left_points;
      ++matches;
    }
    ASSERT_EQ(matches, 2 * pairs);
    CommandOutput js = Report("null", batch, "json");
    EXPECT_EQ(js.code, 0) << js.err;
    const json report = json::parse(js.out);
    EXPECT_EQ(report["verdict"], "fair");
    ASSERT_EQ(report["rows"].size(), 1u) << js.out;
    const json& row = report["rows"][0];
    EXPECT_EQ(row["pairs"], pairs);
    EXPECT_NEAR(row["first_points"].get<double>(), first / matches, 1e-12);
    EXPECT_NEAR(row["left_points"].get<double>(), left / matches, 1e-12);
    EXPECT_LT(row["first_low"].get<double>(), 0.5);
    EXPECT_GT(row["first_high"].get<double>(), 0.5);
  }
  // The batch's dashboard page shows the report (kickoffd on the same data).
  void ExpectTheDashboardShowsIt(const std::string& batch) {
    Daemon kickoffd(data_);
    client::ApiClient api(kickoffd.Endpoint());
    Result<json> page = api.Call("GET", "/v1/batches/" + batch + "/report");
    ASSERT_TRUE(page.ok()) << page.status().ToString() << kickoffd.log();
    int shown = 0;
    for (const json& r : (*page)["reports"]) {
      if (r["kind"] == "null") {
        EXPECT_EQ(r["command"], "kickoff report null " + batch);
        EXPECT_THAT(r["text"].get<std::string>(), HasSubstr("verdict: no bias at the 99% level"));
        EXPECT_EQ(r["json"]["verdict"], "fair");
        ++shown;
      }
    }
    EXPECT_EQ(shown, 1) << page->dump();
  }

  TempDir dir_;
  std::string data_ = dir_.File("data");
};

TEST_F(NullTestE2eTest, ANullTestReportsItsVerdictAndTheSprtReportNamesIt) {
  json sprt = {
      {"name", "sprt-small"},
      {"server", ShortServer()},
      {"matchups",
       {{{"left", "Helios2017"}, {"right", "Cyrus2017"}, {"rounds", 3}, {"swap_sides", true}}}},
      {"sequential",
       {{"test", "head_to_head"},
        {"candidate", "Helios2017"},
        {"baseline", "Cyrus2017"},
        {"elo0", 0},
        {"elo1", 100}}}};
  CommandOutput sprt_run = Run(sprt);
  ASSERT_EQ(sprt_run.code, 0) << sprt_run.out << sprt_run.err;
  CommandOutput before = Report("sprt", "1");
  EXPECT_THAT(before.out, HasSubstr("Null test of this setup: none found (no finished null test "
                                    "on the same server, profile minisim)."));

  json aa = json::parse(ReadFile(SourcePath("configs/matchups/aa-cyrus2017.json")));
  ASSERT_EQ(aa["null_test"], true);
  aa["server"] = ShortServer();
  aa["matchups"][0]["rounds"] = 12;
  CommandOutput run = Run(aa);
  // Seed 41's first 12 pairs: no bias, and `run` says so in its exit code.
  EXPECT_EQ(run.code, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("Null test of batch 2 (aa-cyrus2017)"));
  EXPECT_THAT(run.out, HasSubstr("Cyrus2017 vs Cyrus2017.twin   12      24"));
  EXPECT_THAT(run.out, HasSubstr("verdict: no bias at the 99% level (first-listed "));

  ExpectFiguresOfItsResults("2", 12);

  CommandOutput not_null = Report("null", "1");
  EXPECT_EQ(not_null.code, 2);
  EXPECT_THAT(not_null.err, HasSubstr("batch 1 is not a null test"));

  // The sequential test's baseline is the null test's program.
  CommandOutput after = Report("sprt", "1");
  EXPECT_THAT(after.out, HasSubstr("Null test of this setup: batch 2 (aa-cyrus2017), finished "));
  EXPECT_THAT(after.out, HasSubstr("24 matches in pairs: no bias at the 99% level"));
  EXPECT_THAT(after.out, HasSubstr("matched on the same server (profile minisim) and the "
                                   "baseline's program (Cyrus2017, in the null test as "
                                   "Cyrus2017)."));
  const json sprt_json = json::parse(Report("sprt", "1", "json").out);
  EXPECT_EQ(sprt_json["null_test"]["batch"], 2);
  EXPECT_EQ(sprt_json["null_test"]["verdict"], "fair");

  ExpectTheDashboardShowsIt("2");
}

TEST_F(NullTestE2eTest, RunExitsWithTheVerdictOfTooFewPairs) {
  json aa = json::parse(ReadFile(SourcePath("configs/matchups/aa-oxsy2017.json")));
  aa["server"] = ShortServer();
  aa["matchups"][0]["rounds"] = 3;
  CommandOutput run = Run(aa);
  EXPECT_EQ(run.code, 4) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("batch 1 finished: 6 of 6 matches completed"));
  EXPECT_THAT(run.out, HasSubstr("verdict: no verdict: 3 complete pairs, a null test needs 10\n"));
  EXPECT_EQ(Report("null", "1").code, 4);
}

TEST_F(NullTestE2eTest, ANullTestOfTwoProgramsIsRefusedBeforeAnythingRuns) {
  json aa = json::parse(ReadFile(SourcePath("configs/matchups/aa-cyrus2017.json")));
  aa["matchups"][0]["right"] = "Helios2017";
  CommandOutput run = Run(aa);
  EXPECT_EQ(run.code, 2);
  EXPECT_THAT(run.err, HasSubstr("aa-cyrus2017.json: /matchups/0: a null test puts a team against "
                                 "itself, but \"Cyrus2017\" and \"Helios2017\" run different "
                                 "programs (their argv differ in "));
}

}  // namespace
}  // namespace kickoff::testing
