#include "core/utf8.h"

namespace kickoff {
namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

bool IsContinuation(unsigned char c) { return (c & 0xC0) == 0x80; }

// The length of the well-formed sequence at text[i], or 0 (RFC 3629 table).
size_t SequenceLength(std::string_view text, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const unsigned char c = byte(0);
  const size_t left = text.size() - i;
  if (c < 0x80) {
    return 1;
  }
  size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // the range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    lo = c == 0xE0 ? 0xA0 : 0x80;  // no overlong forms
    hi = c == 0xED ? 0x9F : 0xBF;  // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    lo = c == 0xF0 ? 0x90 : 0x80;
    hi = c == 0xF4 ? 0x8F : 0xBF;  // nothing above U+10FFFF
  } else {
    return 0;
  }
  if (left < n || byte(1) < lo || byte(1) > hi) {
    return 0;
  }
  for (size_t k = 2; k < n; ++k) {
    if (!IsContinuation(byte(k))) {
      return 0;
    }
  }
  return n;
}

}  // namespace

std::string ValidUtf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const size_t n = SequenceLength(text, i);
    if (n == 0) {
      out += kReplacement;
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  return out;
}

std::string Utf8Tail(std::string_view text, size_t n) {
  if (text.size() <= n) {
    return ValidUtf8(text);
  }
  size_t start = text.size() - n;
  // Skip the continuation bytes of a character cut at the front (at most 3).
  for (int k = 0;
       k < 3 && start < text.size() && IsContinuation(static_cast<unsigned char>(text[start]));
       ++k) {
    ++start;
  }
  return ValidUtf8(text.substr(start));
}

std::string Utf8Head(std::string_view text, size_t n) {
  if (text.size() <= n) {
    return ValidUtf8(text);
  }
  size_t end = n;
  // Drop the start of a character cut at the back.
  for (int k = 0; k < 3 && end > 0 && IsContinuation(static_cast<unsigned char>(text[end])); ++k) {
    --end;
  }
  return ValidUtf8(text.substr(0, end));
}

std::string DumpJson(const nlohmann::json& j, int indent) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace kickoff
