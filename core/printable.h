// Text from outside the process (a worker's name, a completion's error, a
// spec's name, a log line, a coordinator's reply) made safe to show on a
// terminal, in a Markdown viewer or in a spreadsheet's CSV import: nothing in
// it can move the cursor, clear the screen, set the window title, ring the
// bell, start a new line, or reorder the text around it.
//
// Printable() makes the text valid UTF-8 (as ValidUtf8 does) and writes
// every control character as a visible escape:
//   \n \r \t                  line feed, carriage return, tab;
//   \xHH                      the other C0 controls (U+0000-U+001F) and DEL;
//   \uHHHH                    the C1 controls (U+0080-U+009F: in UTF-8 a
//                             terminal may take U+009B for CSI), the
//                             bidirectional controls (U+061C, U+200E,
//                             U+200F, U+202A-U+202E, U+2066-U+2069) and the
//                             line and paragraph separators (U+2028, U+2029).
// Everything else is kept as it is, '\' included: the result is for people to
// read (JSON is the format to parse back). It never holds a byte that a
// terminal takes for a control, and Printable(Printable(s)) == Printable(s).
// PrintableLines() is the same but keeps '\n' as a line break, for text of
// several lines (a diagnostic naming several problems); '\r' is escaped all
// the same.
//
// PrintableJson() takes JSON text as DumpJson (core/utf8.h) writes it, which
// escapes the C0 controls but leaves DEL, C1 and the bidirectional controls
// raw, and writes those as \u escapes: the same JSON value, and text a
// terminal shows as it is.
#ifndef KICKOFF_CORE_PRINTABLE_H_
#define KICKOFF_CORE_PRINTABLE_H_

#include <string>
#include <string_view>

namespace kickoff {

std::string Printable(std::string_view text);
std::string PrintableLines(std::string_view text);

std::string PrintableJson(std::string_view json_text);

}  // namespace kickoff

#endif  // KICKOFF_CORE_PRINTABLE_H_
