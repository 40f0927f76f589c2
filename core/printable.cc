#include "core/printable.h"

#include <cstdio>

#include "core/utf8.h"

namespace kickoff {
namespace {

// The code point of the well-formed sequence at text[i], and its length.
// text is valid UTF-8 (ValidUtf8's output).
char32_t Decode(std::string_view text, size_t i, size_t* length) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const unsigned char c = byte(0);
  if (c < 0x80) {
    *length = 1;
    return c;
  }
  const size_t n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : 2;
  char32_t cp = c & (0x7F >> n);
  for (size_t k = 1; k < n; ++k) {
    cp = (cp << 6) | (byte(k) & 0x3F);
  }
  *length = n;
  return cp;
}

// The characters past ASCII written as \u escapes: C1 controls,
// bidirectional controls, line and paragraph separators.
bool IsWideControl(char32_t cp) {
  return (cp >= 0x80 && cp <= 0x9F) || cp == 0x061C || cp == 0x200E || cp == 0x200F ||
         (cp >= 0x2028 && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069);
}

std::string Escape(const char* format, char32_t cp) {
  char buf[16];
  std::snprintf(buf, sizeof buf, format, static_cast<unsigned>(cp));
  return buf;
}

// What Printable writes for cp, or "" to keep it as it is.
std::string EscapeOf(char32_t cp, bool keep_line_breaks) {
  switch (cp) {
    case '\n':
      return keep_line_breaks ? "" : "\\n";
    case '\r':
      return "\\r";
    case '\t':
      return "\\t";
    default:
      break;
  }
  if (cp < 0x20 || cp == 0x7F) {
    return Escape("\\x%02x", cp);
  }
  return IsWideControl(cp) ? Escape("\\u%04x", cp) : "";
}

std::string Shown(std::string_view text, bool keep_line_breaks) {
  const std::string valid = ValidUtf8(text);
  std::string out;
  out.reserve(valid.size());
  for (size_t i = 0, n = 0; i < valid.size(); i += n) {
    const std::string escape = EscapeOf(Decode(valid, i, &n), keep_line_breaks);
    if (escape.empty()) {
      out.append(valid, i, n);
    } else {
      out += escape;
    }
  }
  return out;
}

}  // namespace

std::string Printable(std::string_view text) { return Shown(text, false); }

std::string PrintableLines(std::string_view text) { return Shown(text, true); }

std::string PrintableJson(std::string_view json_text) {
  const std::string valid = ValidUtf8(json_text);
  std::string out;
  out.reserve(valid.size());
  for (size_t i = 0, n = 0; i < valid.size(); i += n) {
    const char32_t cp = Decode(valid, i, &n);
    // Never structural in JSON text, so only ever inside a string.
    if (cp == 0x7F || IsWideControl(cp)) {
      out += Escape("\\u%04x", cp);
    } else {
      out.append(valid, i, n);
    }
  }
  return out;
}

}  // namespace kickoff
