#include "reports/report_table.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace kickoff::reports {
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

// Strings from outside in every cell: the one renderer shows each through
// Printable (issue 37): nothing a terminal acts on, in text, md and csv.
Report Hostile() {
  Report r;
  r.title = "batch \x1b]0;title\a";
  r.views.push_back({{"worker", "n"},
                     {{"w\x1b[2J\r", "1"},
                      {"a|b\\|c<script>", "2"},
                      {"\xC2\x9B"
                       "1m",
                       "3"}}});
  r.notes = {"note\x1b[31m\nsecond"};
  r.data.keys = {"worker", "n", "x"};
  r.data.rows = {{"=1+2", -3, "+0.5"},
                 {"@SUM(A1)", 0.5, "-2+3"},
                 {"\tTAB", nullptr, "\rCR"},
                 {"ok=1", json::array({"\xC2\x9B"}), "a,\x1b[2J"}};
  return r;
}

TEST(ReportTableTest, TextShowsControlCharactersAsEscapesAndAlignsOnThem) {
  EXPECT_EQ(Render(Hostile(), Format::kText),
            "batch \\x1b]0;title\\x07\n"
            "worker           n\n"
            "w\\x1b[2J\\r       1\n"
            "a|b\\|c<script>   2\n"
            "\\u009b1m         3\n"
            "\n"
            "note\\x1b[31m\\nsecond\n");
}

TEST(ReportTableTest, MarkdownEscapesControlsBackslashesPipesAndHtml) {
  EXPECT_EQ(Render(Hostile(), Format::kMarkdown),
            "**batch \\x1b]0;title\\x07**\n\n"
            "| worker | n |\n|---|---|\n"
            "| w\\\\x1b[2J\\\\r | 1 |\n"
            "| a\\|b\\\\\\|c\\<script> | 2 |\n"
            "| \\\\u009b1m | 3 |\n"
            "\nnote\\x1b[31m\\nsecond\n");
}

TEST(ReportTableTest, CsvNeutralisesFormulaStringsAndKeepsNumbers) {
  EXPECT_EQ(Render(Hostile(), Format::kCsv),
            "worker,n,x\n"
            "'=1+2,-3,'+0.5\n"
            "'@SUM(A1),0.5,'-2+3\n"
            "\\tTAB,,\\rCR\n"
            "ok=1,\"[\"\"\\u009b\"\"]\",\"a,\\x1b[2J\"\n");
}

TEST(ReportTableTest, JsonEscapesWhatTerminalsActOnAndKeepsTheValues) {
  const std::string text = Render(Hostile(), Format::kJson);
  EXPECT_EQ(text.find("\xC2\x9B"), std::string::npos) << text;  // raw CSI
  EXPECT_EQ(text.find('\x1b'), std::string::npos);
  const json j = json::parse(text);
  EXPECT_EQ(j["rows"][3]["n"], json::array({"\xC2\x9B"}));
  EXPECT_EQ(j["rows"][0]["n"], -3);
  EXPECT_EQ(j["title"], "batch \x1b]0;title\a");
}

TEST(ReportTableTest, FormatsAreNamedAndOthersRefused) {
  EXPECT_EQ(*ParseFormat("md"), Format::kMarkdown);
  EXPECT_EQ(*ParseFormat("csv"), Format::kCsv);
  EXPECT_EQ(ParseFormat("ids").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace kickoff::reports
