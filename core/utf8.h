// Text from outside the process (a team's or the server's output, a log
// line, a client's field) made fit for JSON and log lines: valid UTF-8.
//
// ValidUtf8() keeps every well-formed UTF-8 sequence and replaces each byte
// that does not start one (a Latin-1 byte, a stray continuation byte, an
// overlong form, a surrogate, a sequence cut short) with U+FFFD. Utf8Tail()
// and Utf8Head() cut text to at most n bytes on a character boundary.
// DumpJson() writes JSON that never throws: invalid UTF-8 in a string is
// replaced, as ValidUtf8 does.
#ifndef KICKOFF_CORE_UTF8_H_
#define KICKOFF_CORE_UTF8_H_

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace kickoff {

std::string ValidUtf8(std::string_view text);

// The last at most n bytes of text, not starting inside a character, made valid.
std::string Utf8Tail(std::string_view text, size_t n);
// The first at most n bytes of text, not ending inside a character, made valid.
std::string Utf8Head(std::string_view text, size_t n);

// j.dump(indent) with invalid UTF-8 replaced instead of a type_error.
std::string DumpJson(const nlohmann::json& j, int indent = -1);

}  // namespace kickoff

#endif  // KICKOFF_CORE_UTF8_H_
