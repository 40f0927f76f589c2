#include "core/names.h"

namespace kickoff {
namespace {

bool IsWordChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

bool IsNameOf(std::string_view name, size_t max_len) {
  if (name.empty() || name.size() > max_len || name.front() == '.') {
    return false;
  }
  for (char c : name) {
    if (!IsWordChar(c) && c != '.') {
      return false;
    }
  }
  return name.find("..") == std::string_view::npos;
}

}  // namespace

bool IsValidRcssTeamName(std::string_view name) {
  if (name.empty() || name.size() > 15) {
    return false;
  }
  for (char c : name) {
    if (!IsWordChar(c)) {
      return false;
    }
  }
  return true;
}

bool IsValidConfigName(std::string_view name) { return IsNameOf(name, 64); }

bool IsSafeFileName(std::string_view name) { return IsNameOf(name, 128); }

}  // namespace kickoff
