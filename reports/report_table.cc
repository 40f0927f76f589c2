#include "reports/report_table.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/printable.h"
#include "core/utf8.h"

namespace kickoff::reports {
namespace {

// Every string of a report may hold text from outside (a worker's name, an
// error, a team's): each is shown through Printable here, once, for every
// table the CLI prints. The view with each header and cell made printable
// by cell().
View Escaped(const View& v, std::string (*cell)(std::string_view)) {
  View out;
  for (const std::string& h : v.headers) {
    out.headers.push_back(cell(h));
  }
  for (const auto& row : v.rows) {
    std::vector<std::string>& r = out.rows.emplace_back();
    for (const std::string& c : row) {
      r.push_back(cell(c));
    }
  }
  return out;
}

// Display columns of UTF-8 text: one per character (the en dash and the
// arrows of the reports are one column, three bytes).
size_t Columns(const std::string& s) {
  size_t cols = 0;
  for (unsigned char c : s) {
    cols += (c & 0xC0) != 0x80 ? 1 : 0;
  }
  return cols;
}

void ViewText(const View& view, std::ostream& o) {
  const View v = Escaped(view, Printable);
  std::vector<size_t> width(v.headers.size());
  for (size_t c = 0; c < v.headers.size(); ++c) {
    width[c] = Columns(v.headers[c]);
    for (const auto& row : v.rows) {
      width[c] = std::max(width[c], Columns(row[c]));
    }
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (size_t c = 0; c < cells.size(); ++c) {
      s += cells[c];
      if (c + 1 < cells.size()) {
        s += std::string(width[c] - Columns(cells[c]) + 3, ' ');
      }
    }
    o << s.substr(0, s.find_last_not_of(' ') + 1) << "\n";
  };
  line(v.headers);
  for (const auto& row : v.rows) {
    line(row);
  }
}

// Printable, with what Markdown would act on escaped: a backslash (so that
// a cell's backslash before '|' cannot end it), '|' (a cell's end) and '<'
// (raw HTML).
std::string MdCell(std::string_view s) {
  std::string out;
  for (char c : Printable(s)) {
    if (c == '\\' || c == '|' || c == '<') {
      out += '\\';
    }
    out += c;
  }
  return out;
}

void ViewMarkdown(const View& view, std::ostream& o) {
  const View v = Escaped(view, MdCell);
  auto line = [&](const std::vector<std::string>& cells) {
    for (const std::string& c : cells) {
      o << "| " << c << " ";
    }
    o << "|\n";
  };
  line(v.headers);
  for (size_t c = 0; c < v.headers.size(); ++c) {
    o << "|---";
  }
  o << "|\n";
  for (const auto& row : v.rows) {
    line(row);
  }
}

// A field quoted when it needs to be (a comma or a quote: line breaks are
// escaped before).
std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    return s;
  }
  std::string q = "\"";
  for (char c : s) {
    q += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return q + "\"";
}

// A string cell: printable, and with a leading ' when a spreadsheet would
// take it for a formula (it starts with = + - @, or a tab or carriage
// return, which Printable has escaped already).
std::string CsvText(std::string_view s) {
  std::string shown = Printable(s);
  if (!shown.empty() && std::string_view("=+-@\t\r").find(shown[0]) != std::string_view::npos) {
    shown.insert(0, 1, '\'');
  }
  return CsvField(shown);
}

// A string as CsvText; a number, bool, array or object as JSON writes it (a
// number as it is: -3 stays a number).
std::string CsvValue(const nlohmann::json& v) {
  if (v.is_null()) {
    return "";
  }
  if (v.is_string()) {
    return CsvText(v.get<std::string>());  // json: a value the report made, not input
  }
  return CsvField(PrintableJson(DumpJson(v)));
}

std::string Csv(const Data& d) {
  std::ostringstream o;
  for (size_t c = 0; c < d.keys.size(); ++c) {
    o << (c ? "," : "") << CsvText(d.keys[c]);
  }
  o << "\n";
  for (const auto& row : d.rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      o << (c ? "," : "") << CsvValue(row[c]);
    }
    o << "\n";
  }
  return o.str();
}

std::string Json(const Report& r) {
  if (r.json_document) {
    return PrintableJson(DumpJson(*r.json_document, 2)) + "\n";
  }
  nlohmann::json doc = {{"title", r.title}};
  doc.update(r.meta);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r.data.rows) {
    nlohmann::json o = nlohmann::json::object();
    for (size_t c = 0; c < row.size(); ++c) {
      o[r.data.keys[c]] = row[c];
    }
    rows.push_back(std::move(o));
  }
  doc["rows"] = std::move(rows);
  return PrintableJson(DumpJson(doc, 2)) + "\n";
}

bool Empty(const Report& r) {
  return std::all_of(r.views.begin(), r.views.end(), [](const View& v) { return v.rows.empty(); });
}

// The title as given, the views each laid out by view(), a blank line
// between them, then the notes, each made printable.
std::string Layout(const Report& r, const std::string& title,
                   void (*view)(const View&, std::ostream&)) {
  std::ostringstream o;
  o << title;
  for (size_t i = 0; i < r.views.size(); ++i) {
    o << (i ? "\n" : "");
    view(r.views[i], o);
  }
  for (size_t i = 0; i < r.notes.size(); ++i) {
    o << (i == 0 ? "\n" : "") << Printable(r.notes[i]) << "\n";
  }
  return o.str();
}

std::string Text(const Report& r) {
  if (Empty(r) && !r.text_when_empty.empty()) {
    return Printable(r.text_when_empty) + "\n";
  }
  return Layout(r, r.title.empty() ? "" : Printable(r.title) + "\n", ViewText);
}

std::string Markdown(const Report& r) {
  return Layout(r, r.title.empty() ? "" : "**" + Printable(r.title) + "**\n\n", ViewMarkdown);
}

}  // namespace

Result<Format> ParseFormat(const std::string& s) {
  if (s == "text") {
    return Format::kText;
  }
  if (s == "md") {
    return Format::kMarkdown;
  }
  if (s == "csv") {
    return Format::kCsv;
  }
  if (s == "json") {
    return Format::kJson;
  }
  return Status::InvalidArgument("--format: \"" + s + "\" is not one of text, md, csv, json");
}

std::string Render(const Report& report, Format format) {
  switch (format) {
    case Format::kMarkdown:
      return Markdown(report);
    case Format::kCsv:
      return Csv(report.data);
    case Format::kJson:
      return Json(report);
    case Format::kText:
      break;
  }
  return Text(report);
}

std::string Fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string Signed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%+.*f", decimals, v);
  return buf;
}

}  // namespace kickoff::reports
