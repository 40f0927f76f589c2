// Statistics against values computed by hand (Student's t table values, and
// a Simpson integration of the t density in Python for the Welch p-value).
#include "analysis/stats.h"

#include <gtest/gtest.h>

#include <cmath>

#include "analysis/comparison.h"

namespace kickoff::analysis {
namespace {

TEST(StatsTest, StudentTAgainstTables) {
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.706204736, 1e-6);
  EXPECT_NEAR(StudentTQuantile(0.975, 4), 2.776445105, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.975, 9), 2.262157163, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.975, 29), 2.045229642, 1e-8);
  EXPECT_NEAR(StudentTQuantile(0.975, 1e6), 1.959966, 1e-5);
  EXPECT_NEAR(StudentTCdf(2.0, 5), 0.949030260585, 1e-10);
  EXPECT_NEAR(StudentTCdf(-2.0, 5), 1 - 0.949030260585, 1e-10);
  EXPECT_DOUBLE_EQ(StudentTCdf(0, 7), 0.5);
  EXPECT_NEAR(NormalCdf(1.96), 0.9750021048517795, 1e-12);
  // Out of the domain: NaN, not an exception in a report.
  EXPECT_TRUE(std::isnan(StudentTQuantile(0.975, 0)));
  EXPECT_TRUE(std::isnan(StudentTCdf(1.0, -1)));
}

TEST(StatsTest, MeanAndTInterval) {
  Summary s = Summarise({0, 1, 1, 2, -1, 3, 0, 2, 1, 1});
  EXPECT_EQ(s.n, 10);
  EXPECT_DOUBLE_EQ(s.mean, 1.0);
  EXPECT_NEAR(s.sd, 1.1547005383792515, 1e-12);
  EXPECT_NEAR(s.ci95.low, 0.17397699546867273, 1e-8);
  EXPECT_NEAR(s.ci95.high, 1.8260230045313273, 1e-8);
  Summary one = Summarise({2});
  EXPECT_EQ(one.ci95.low, 2);
  EXPECT_EQ(one.ci95.high, 2);
  EXPECT_EQ(Summarise({}).n, 0);
}

TEST(StatsTest, WilsonInterval) {
  Interval w = Wilson(7, 20);
  EXPECT_NEAR(w.low, 0.18119182410108206, 1e-12);
  EXPECT_NEAR(w.high, 0.5671457233147638, 1e-12);
  Interval none = Wilson(0, 10);
  EXPECT_EQ(none.low, 0);
  EXPECT_NEAR(none.high, 0.2775, 1e-4);
  Interval all = Wilson(10, 10);
  EXPECT_NEAR(all.low, 0.7225, 1e-4);
  EXPECT_NEAR(all.high, 1, 1e-12);
}

TEST(StatsTest, WelchTTest) {
  TestResult r = WelchT({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10});
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.statistic, -1.8973665961010275, 1e-12);
  EXPECT_NEAR(r.df, 5.882352941176471, 1e-12);
  EXPECT_NEAR(r.p, 0.10753119493063312, 1e-6);  // the stated tolerance
  TestResult same = WelchT({1, 1, 1}, {1, 1});
  EXPECT_TRUE(same.valid);
  EXPECT_EQ(same.p, 1);
  TestResult apart = WelchT({1, 1, 1}, {2, 2});
  EXPECT_EQ(apart.p, 0);
  EXPECT_FALSE(WelchT({1}, {1, 2, 3}).valid);
}

TEST(StatsTest, TwoProportions) {
  TestResult r = TwoProportionZ(30, 50, 20, 50);
  ASSERT_TRUE(r.valid);
  EXPECT_NEAR(r.statistic, 2.0, 1e-12);
  EXPECT_NEAR(r.p, 0.04550026389635844, 1e-12);
  EXPECT_FALSE(TwoProportionZ(1, 0, 1, 2).valid);
}

TEST(ComparisonTest, ViewsFoldBothSidesAndCountWhatIsLeftOut) {
  std::vector<MatchRecord> rs = {
      {"A", "H", 2, 1, "completed"}, {"H", "A", 0, 0, "completed"},
      {"H", "A", 3, 1, "completed"}, {"A", "H", std::nullopt, std::nullopt, "timeout"},
      {"A", "H", 1, 0, "invalid"},   {"B", "H", 1, 1, "completed"},
      {"H", "B", 0, 2, "completed"}, {"A", "G", 4, 0, "completed"},
      {"A", "B", 1, 0, "completed"}, {"B", "H", std::nullopt, std::nullopt, ""}};
  TeamView a = ViewOf(rs, "A", "H");
  EXPECT_EQ(a.valid, 3);
  EXPECT_EQ(a.wins, 1);
  EXPECT_EQ(a.draws, 1);
  EXPECT_EQ(a.losses, 1);
  EXPECT_EQ(a.goals_for, (std::vector<double>{2, 0, 1}));
  EXPECT_EQ(a.goal_diff, (std::vector<double>{1, 0, -2}));
  EXPECT_DOUBLE_EQ(a.mean_for, 1.0);
  EXPECT_DOUBLE_EQ(a.mean_against, 4.0 / 3);
  EXPECT_EQ(a.LeftOut(), 2);
  EXPECT_EQ(a.left_out.at("timeout"), 1);
  EXPECT_EQ(a.left_out.at("invalid"), 1);
  Table3 t = BuildTable3(rs, "A", "B");
  ASSERT_EQ(t.rows.size(), 2u);  // H and G; A v B is not a row
  EXPECT_EQ(t.rows[0].opponent, "H");
  EXPECT_EQ(t.rows[0].candidate.valid, 2);
  EXPECT_EQ(t.rows[0].candidate.left_out.at("not played"), 1);
  EXPECT_EQ(t.rows[1].opponent, "G");
  EXPECT_EQ(t.rows[1].candidate.valid, 0);
  EXPECT_NEAR(t.rows[0].difference.goal_diff_change, 1.0 - (-1.0 / 3), 1e-12);
}

}  // namespace
}  // namespace kickoff::analysis
