#include "cli/report_table.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace kickoff::cli {
namespace {

using nlohmann::json;

Report Sample() {
  Report r;
  r.title = "t";
  r.views.push_back({{"team", "score", "note"}, {{"A", "1 – 2", "x|y"}, {"Bbbbbb", "-", ""}}});
  r.notes = {"n1"};
  r.data.keys = {"team", "goals", "reason"};
  r.data.rows = {{"A", 1.5, "has, a comma"}, {"B \"q\"", nullptr, json::array({1, 2})}};
  r.meta = {{"alpha", 0.05}};
  return r;
}

TEST(ReportTableTest, TextAlignsByDisplayColumnsAndEndsWithTheNotes) {
  // The en dash is one column (three bytes); no trailing spaces.
  EXPECT_EQ(Render(Sample(), Format::kText),
            "t\n"
            "team     score   note\n"
            "A        1 – 2   x|y\n"
            "Bbbbbb   -\n"
            "\n"
            "n1\n");
}

TEST(ReportTableTest, MarkdownEscapesPipes) {
  EXPECT_EQ(Render(Sample(), Format::kMarkdown),
            "**t**\n\n"
            "| team | score | note |\n|---|---|---|\n"
            "| A | 1 – 2 | x\\|y |\n"
            "| Bbbbbb | - |  |\n"
            "\nn1\n");
}

TEST(ReportTableTest, CsvQuotesWhatNeedsItAndLeavesNullEmpty) {
  EXPECT_EQ(Render(Sample(), Format::kCsv),
            "team,goals,reason\n"
            "A,1.5,\"has, a comma\"\n"
            "\"B \"\"q\"\"\",,\"[1,2]\"\n");
}

TEST(ReportTableTest, JsonHasTheTitleTheMetaAndARowPerRecord) {
  const json j = json::parse(Render(Sample(), Format::kJson));
  EXPECT_EQ(j, json::parse(R"({"title": "t", "alpha": 0.05, "rows": [
      {"team": "A", "goals": 1.5, "reason": "has, a comma"},
      {"team": "B \"q\"", "goals": null, "reason": [1, 2]}]})"));
  Report whole = Sample();
  whole.json_document = json{{"as", "sent"}};
  EXPECT_EQ(json::parse(Render(whole, Format::kJson)), json({{"as", "sent"}}));
}

TEST(ReportTableTest, AnEmptyReportCanSaySoInText) {
  Report r;
  r.views.push_back({{"a"}, {}});
  EXPECT_EQ(Render(r, Format::kText), "a\n");
  r.text_when_empty = "nothing yet";
  EXPECT_EQ(Render(r, Format::kText), "nothing yet\n");
  EXPECT_EQ(Render(r, Format::kMarkdown), "| a |\n|---|\n");  // md and the data stay tables
}

TEST(ReportTableTest, FormatsAreNamedAndOthersRefused) {
  EXPECT_EQ(*ParseFormat("md"), Format::kMarkdown);
  EXPECT_EQ(*ParseFormat("csv"), Format::kCsv);
  EXPECT_EQ(ParseFormat("ids").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace kickoff::cli
