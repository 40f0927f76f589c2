#include "cli/report_command.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace kickoff::cli {
namespace {

using nlohmann::json;

json Models() {
  auto m = [](int64_t task, const std::string& team, const std::string& level, double t1, double t2, int64_t n) {
    return json{{"task", task},
                {"batch", 3},
                {"team", team},
                {"level", level},
                {"samples", n},
                {"artifact", team + "." + level + ".model"},
                {"metrics", {{"top1", t1}, {"top2", t2}, {"split", {{"test", {{"samples", n / 7}}}}}}}};
  };
  return {{"models",
           {m(10, "Helios2017", "low", 0.1, 0.2, 900), m(11, "Helios2017", "low", 0.41, 0.694, 3003),
            m(12, "Helios2017", "high", 0.5654, 0.7912, 3003), m(13, "Gliders2016", "mid", 0.333, 0.5, 70)}}};
}

TEST(ReportTable2Test, TextKeepsTheNewestModelPerTeamAndLevel) {
  auto t = FormatTable2(Models(), "text");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(*t,
            "Table 2: receiver prediction, top-1 / top-2 accuracy on held-out matches (samples)\n"
            "team                 low (92)                 mid (352)                high (385)              \n"
            "Helios2017           0.410 / 0.694 (3003)     -                        0.565 / 0.791 (3003)    \n"
            "Gliders2016          -                        0.333 / 0.500 (70)       -                       \n");
}

TEST(ReportTable2Test, MarkdownCsvAndJson) {
  auto md = FormatTable2(Models(), "md");
  ASSERT_TRUE(md.ok());
  EXPECT_THAT(*md, ::testing::StartsWith("| team | low | mid | high |\n|---|---|---|---|\n"
                                         "| Helios2017 | 0.410 / 0.694 (3003) | - | 0.565 / 0.791 (3003) |\n"));
  auto csv = FormatTable2(Models(), "csv");
  ASSERT_TRUE(csv.ok());
  EXPECT_EQ(*csv,
            "team,level,top1,top2,samples,test_samples,batch,task\n"
            "Helios2017,low,0.410,0.694,3003,429,3,11\n"
            "Helios2017,high,0.565,0.791,3003,429,3,12\n"
            "Gliders2016,mid,0.333,0.500,70,10,3,13\n");
  auto j = FormatTable2(Models(), "json");
  ASSERT_TRUE(j.ok());
  json parsed = json::parse(*j);
  EXPECT_EQ(parsed["table2"][0]["high"]["top1"], 0.5654);
  EXPECT_FALSE(parsed["table2"][0].contains("mid"));
  EXPECT_EQ(FormatTable2(Models(), "xml").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(*FormatTable2(json{{"models", json::array()}}, "text"), "no trained models yet\n");
}

}  // namespace
}  // namespace kickoff::cli
