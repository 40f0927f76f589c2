#include "reports/report_command.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/comparison.h"

namespace kickoff::reports {
namespace {

using nlohmann::json;

json ModelsJson() {
  auto m = [](int64_t task, const std::string& team, const std::string& level, double t1, double t2,
              int64_t n) {
    return json{
        {"task", task},
        {"batch", 3},
        {"team", team},
        {"level", level},
        {"samples", n},
        {"artifact", team + "." + level + ".model"},
        {"metrics", {{"top1", t1}, {"top2", t2}, {"split", {{"test", {{"samples", n / 7}}}}}}}};
  };
  json possession = m(14, "Helios2017", "high", 0.81, 0.9, 12000);
  possession["sampling"] = "possession";
  possession["metrics"]["samples_per_match"] = 612.4;
  possession["metrics"]["baselines"] = {{"most_frequent", {{"top1", 0.12}, {"top2", 0.21}}},
                                        {"nearest_teammate", {{"top1", 0.05}, {"top2", 0.5}}},
                                        {"holder", {{"top1", 0.79}, {"top2", 0.84}}}};
  return {{"models",
           {m(10, "Helios2017", "low", 0.1, 0.2, 900), possession,
            m(11, "Helios2017", "low", 0.41, 0.694, 3003),
            m(12, "Helios2017", "high", 0.5654, 0.7912, 3003),
            m(13, "Gliders2016", "mid", 0.333, 0.5, 70)}}};
}

msg::ModelList Models() {
  Result<msg::ModelList> r = msg::ModelList::FromJson(ModelsJson(), "models");
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : msg::ModelList{};
}

TEST(ReportTable2Test, TextKeepsTheNewestModelPerTeamSamplingAndLevel) {
  // A row per team and sampling, pass first; baselines where the trainer wrote them.
  EXPECT_EQ(
      Render(Table2Report(Models()), Format::kText),
      "Table 2: receiver prediction, top-1 / top-2 accuracy on held-out matches\n"
      "team          sampling     samples (per match)   low (92)        mid (352)       high "
      "(385)\n"
      "Helios2017    pass         3003                  0.410 / 0.694   -               0.565 / "
      "0.791\n"
      "Helios2017    possession   12000 (612.4)         -               -               0.810 / "
      "0.900\n"
      "Gliders2016   pass         70                    -               0.333 / 0.500   -\n"
      "\n"
      "baselines    sampling     most frequent   nearest team-mate   holder\n"
      "Helios2017   possession   0.120 / 0.210   0.050 / 0.500       0.790 / 0.840\n"
      "\n"
      "Each level: top-1 / top-2 of the newest model of the team, sampling and level; samples in "
      "its dataset (per match of the team, before the cap).\n"
      "Baselines, on the same test rows: the most frequent receiver of the training rows; the "
      "team-mate nearest the ball (not the passer); the holder itself, then the nearest.\n"
      "pass: the passer's last kick before a team-mate's touch. possession: every play_on cycle "
      "the team holds the ball, labelled with its next holder, itself included.\n");
}

TEST(ReportTable2Test, MarkdownCsvAndJson) {
  const Report report = Table2Report(Models());
  EXPECT_THAT(
      Render(report, Format::kMarkdown),
      ::testing::HasSubstr("| team | sampling | samples (per match) | low (92) | mid (352) | high "
                           "(385) |\n|---|---|---|---|---|---|\n"
                           "| Helios2017 | pass | 3003 | 0.410 / 0.694 | - | 0.565 / 0.791 |\n"));
  // The data: a row per team, sampling and level, the figures as they are.
  EXPECT_EQ(Render(report, Format::kCsv),
            "team,sampling,level,top1,top2,samples,samples_per_match,test_samples,"
            "most_frequent_top1,most_frequent_top2,nearest_teammate_top1,nearest_teammate_top2,"
            "holder_top1,holder_top2,batch,task\n"
            "Helios2017,pass,low,0.41,0.694,3003,,429,,,,,,,3,11\n"
            "Helios2017,pass,high,0.5654,0.7912,3003,,429,,,,,,,3,12\n"
            "Helios2017,possession,high,0.81,0.9,12000,612.4,1714,0.12,0.21,0.05,0.5,0.79,0.84,3,"
            "14\n"
            "Gliders2016,pass,mid,0.333,0.5,70,,10,,,,,,,3,13\n");
  json parsed = json::parse(Render(report, Format::kJson));
  EXPECT_EQ(parsed["title"], report.title);
  ASSERT_EQ(parsed["rows"].size(), 4u);
  EXPECT_EQ(parsed["rows"][1]["level"], "high");
  EXPECT_EQ(parsed["rows"][1]["top1"], 0.5654);
  EXPECT_EQ(ParseFormat("xml").status().message(),
            "--format: \"xml\" is not one of text, md, csv, json");
  EXPECT_EQ(Render(Table2Report(msg::ModelList{}), Format::kText), "no trained models yet\n");
}

TEST(ReportTable2Test, AModelWithoutTop1OrWithAnUnknownLevelIsNamed) {
  json j = ModelsJson();
  j["models"][2]["metrics"].erase("top1");
  j["models"][3]["level"] = "ultra";
  j["models"][0]["sampling"] = "every";
  EXPECT_EQ(msg::ModelList::FromJson(j, "the models").status().message(),
            "the models: /models/0/sampling: must be pass or possession, not \"every\"\n"
            "the models: /models/2/metrics: missing key \"top1\"\n"
            "the models: /models/3/level: must be low, mid or high, not \"ultra\"");
}

}  // namespace
}  // namespace kickoff::reports

namespace kickoff::reports {
namespace {

std::vector<analysis::MatchRecord> FixedResults() {
  // Cyrus2017 and Cyrus2018 against Helios2017, both sides, and one timeout.
  return {{"Cyrus2017", "Helios2017", 1, 2, "completed"},
          {"Helios2017", "Cyrus2017", 3, 0, "completed"},
          {"Cyrus2017", "Helios2017", 2, 2, "completed"},
          {"Helios2017", "Cyrus2017", 1, 1, "completed"},
          {"Cyrus2018", "Helios2017", 2, 1, "completed"},
          {"Helios2017", "Cyrus2018", 0, 1, "completed"},
          {"Cyrus2018", "Helios2017", 1, 1, "completed"},
          {"Helios2017", "Cyrus2018", 2, 3, "completed"},
          {"Cyrus2018", "Helios2017", std::nullopt, std::nullopt, "timeout"}};
}

// By hand: goal differences -1 -3 0 0 (mean -1, variance 2) and 1 1 0 1
// (mean 0.75, variance 0.25); Welch's t = 1.75 / 0.75 = 2.333 with 3.74
// degrees of freedom, two-sided p = 0.0845 (Simpson integration of the t
// density); the t interval of -1 is -1 ± 3.182 · 1.414 / 2.
TEST(ReportTable3Test, TextForAFixedSetOfResults) {
  analysis::Table3 t = analysis::BuildTable3(FixedResults(), "Cyrus2017", "Cyrus2018");
  const Report report = Table3Report(t, "Table 3: test");
  const std::string text = Render(report, Format::kText);
  const std::string expected =
      "Table 3: test\n"
      "opponent     Cyrus2017         Cyrus2018         goal diff change   p (Welch)\n"
      "Helios2017   1.0 – 2.0 (n=4)   1.8 – 1.0 (n=4)   +1.75              0.085\n"
      "\n"
      "opponent     team        W-D-L   goal diff [95% CI]     win rate [95% Wilson]   left out\n"
      "Helios2017   Cyrus2017   0-2-2   -1.00 [-3.25, +1.25]   0.00 [0.00, 0.49]       0\n"
      "Helios2017   Cyrus2018   3-1-0   +0.75 [-0.05, +1.55]   0.75 [0.30, 0.95]       1 timeout\n"
      "\n"
      "Cells: mean goals for – against per match";
  EXPECT_TRUE(text.starts_with(expected)) << text;
  // The data: a row per opponent and team, the test on the candidate's.
  const std::string csv = Render(report, Format::kCsv);
  EXPECT_THAT(csv, ::testing::StartsWith(
                       "opponent,team,role,valid,left_out,left_out_outcomes,mean_for,"
                       "mean_against,wins,draws,losses,goal_diff,goal_diff_sd,goal_diff_ci_low,"
                       "goal_diff_ci_high,win_rate,win_rate_ci_low,win_rate_ci_high,"
                       "goal_diff_change,welch_t,welch_df,p\n"
                       "Helios2017,Cyrus2017,baseline,4,0,,1.0,2.0,0,2,2,-1.0,"));
  EXPECT_THAT(csv, ::testing::HasSubstr("\nHelios2017,Cyrus2018,candidate,4,1,1 timeout,1.75,"));
  json j = json::parse(Render(report, Format::kJson));
  EXPECT_EQ(j["baseline"], "Cyrus2017");
  EXPECT_EQ(j["rows"][0]["welch_t"], nullptr);
  EXPECT_NEAR(j["rows"][1]["welch_t"].get<double>(), 2.333, 1e-3);
  EXPECT_NEAR(j["rows"][1]["p"].get<double>(), 0.0845, 1e-3);
  EXPECT_THAT(Render(report, Format::kMarkdown),
              ::testing::HasSubstr("| Helios2017 | Cyrus2018 | 3-1-0 | +0.75 [-0.05, +1.55] |"));
}

TEST(ReportCompareTest, RegressionsNeedASignificantDrop) {
  std::vector<analysis::MatchRecord> old_r, worse, noisy;
  for (int i = 0; i < 12; ++i) {
    old_r.push_back({"A", "H", 2, 0, "completed"});
    old_r.push_back({"H", "A", 0, 1 + i % 2, "completed"});
    worse.push_back({"A", "H", 0, 1, "completed"});
    worse.push_back({"H", "A", 1 + i % 2, 0, "completed"});
    noisy.push_back({"A", "H", i % 3, 1, "completed"});
    noisy.push_back({"H", "A", 1, 2 - i % 3 + 1, "completed"});
  }
  auto rows = ComparePairings({{"A", "H"}, {"A", "G"}}, old_r, worse, 0.05);
  ASSERT_EQ(rows.size(), 1u);  // A v G was not played before
  EXPECT_TRUE(rows[0].regressed);
  EXPECT_LT(rows[0].difference.goal_diff_change, 0);
  EXPECT_LT(rows[0].difference.goal_diff_test.p, 0.001);
  EXPECT_FALSE(ComparePairings({{"A", "H"}}, old_r, old_r, 0.05)[0].regressed);
  EXPECT_FALSE(ComparePairings({{"A", "H"}}, worse, old_r, 0.05)[0]
                   .regressed);  // better is not a regression
  const Report report = CompareReport(rows, "t", 0.05);
  const std::string text = Render(report, Format::kText);
  EXPECT_THAT(text, ::testing::HasSubstr("REGRESSION"));
  EXPECT_THAT(text, ::testing::HasSubstr("1 regression(s) at alpha 0.050"));
  // compare has its csv too, with the tests' figures.
  const std::string csv = Render(report, Format::kCsv);
  EXPECT_THAT(csv, ::testing::StartsWith(
                       "team,opponent,old_valid,new_valid,old_goal_diff,new_goal_diff,"
                       "goal_diff_change,welch_t,welch_df,welch_p,old_win_rate,new_win_rate,"
                       "win_rate_change,z,z_p,regressed\nA,H,24,24,"));
  EXPECT_THAT(csv, ::testing::EndsWith(",true\n"));
  EXPECT_EQ(json::parse(Render(report, Format::kJson))["regressions"], 1);
}

}  // namespace
}  // namespace kickoff::reports
