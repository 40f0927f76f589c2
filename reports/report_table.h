// Report: the one layout of every table kickoff prints (results, table2,
// table3, compare). A report has what people read, views (tables of text
// cells, for text and Markdown) and notes under them, and what programs
// read, data (one row per record, of JSON values, for CSV and JSON). The two
// differ on purpose: Table 2 shows a team a row and a level a column, its
// data has a row per team and level; an interval is one cell to read and two
// numbers to compute with.
//
//   text: the title, each view with its columns aligned (display columns,
//         UTF-8 aware), a blank line between views, the notes.
//   md:   the title in bold, each view as a pipe table ('\', '|' and '<'
//         in a cell escaped), the notes.
//   csv:  the data's keys, then its rows (strings quoted when needed, null
//         empty, numbers as JSON writes them); a string that a spreadsheet
//         would take for a formula (starting with = + - @) gets a leading '.
//   json: {"title", the fields of `meta`, "rows": [{key: value}]}, or
//         `json_document` when a report sets it (results: the rows whole).
// Any string may come from outside (a worker's name, an error, a team's):
// in text, md and csv every one is shown through Printable (core/
// printable.h), so that no control character reaches the terminal; json
// escapes them as JSON does (PrintableJson: DEL, C1 and the bidirectional
// controls too).
#ifndef KICKOFF_REPORTS_REPORT_TABLE_H_
#define KICKOFF_REPORTS_REPORT_TABLE_H_

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"

namespace kickoff::reports {

enum class Format { kText, kMarkdown, kCsv, kJson };

// "text", "md", "csv" or "json"; else InvalidArgument naming the flag.
Result<Format> ParseFormat(const std::string& s);

struct View {
  std::vector<std::string> headers;
  std::vector<std::vector<std::string>> rows;  // each as long as headers
};

struct Data {
  std::vector<std::string> keys;
  std::vector<std::vector<nlohmann::json>> rows;  // each as long as keys
};

struct Report {
  std::string title;
  std::vector<View> views;
  std::vector<std::string> notes;  // lines after the views (text and md)
  Data data;
  nlohmann::json meta = nlohmann::json::object();  // more top-level fields of the json
  std::optional<nlohmann::json> json_document;     // replaces the json rendering
  // What text prints instead of empty views ("" = the views as they are).
  std::string text_when_empty;
};

std::string Render(const Report& report, Format format);

// A fixed-point number ("%.*f"), and one with its sign ("%+.*f").
std::string Fixed(double v, int decimals);
std::string Signed(double v, int decimals);

}  // namespace kickoff::reports

#endif  // KICKOFF_REPORTS_REPORT_TABLE_H_
