// A cursor over rcssserver-style S-expressions (messages and log records) such as
// "(kick 100 -30)(done)" or "(fullstate 12 (pmode play_on) ...)".
// It never allocates; every call returns false and leaves the position
// unchanged when the input does not have the expected shape.
#ifndef KICKOFF_CORE_SEXP_H_
#define KICKOFF_CORE_SEXP_H_

#include <charconv>
#include <string_view>

namespace kickoff {

class SexpCursor {
 public:
  explicit SexpCursor(std::string_view s) : s_(s) {}

  bool AtEnd() {
    SkipSpace();
    return i_ >= s_.size();
  }
  bool Open() { return Expect('('); }
  bool Close() { return Expect(')'); }
  bool PeekOpen() {
    SkipSpace();
    return i_ < s_.size() && s_[i_] == '(';
  }
  bool PeekClose() {
    SkipSpace();
    return i_ < s_.size() && s_[i_] == ')';
  }
  // A bare word or number, or a "quoted string" (without its quotes).
  bool Atom(std::string_view* out) {
    SkipSpace();
    if (i_ >= s_.size() || s_[i_] == '(' || s_[i_] == ')') {
      return false;
    }
    if (s_[i_] == '"') {
      size_t end = s_.find('"', i_ + 1);
      if (end == std::string_view::npos) {
        return false;
      }
      *out = s_.substr(i_ + 1, end - i_ - 1);
      i_ = end + 1;
      return true;
    }
    size_t start = i_;
    while (i_ < s_.size() && !IsSpace(s_[i_]) && s_[i_] != '(' && s_[i_] != ')') {
      ++i_;
    }
    *out = s_.substr(start, i_ - start);
    return true;
  }
  bool Word(std::string_view want) {
    size_t save = i_;
    std::string_view a;
    if (Atom(&a) && a == want) {
      return true;
    }
    i_ = save;
    return false;
  }
  bool Number(double* out) {
    size_t save = i_;
    std::string_view a;
    if (!Atom(&a) || !ParseDouble(a, out)) {
      i_ = save;
      return false;
    }
    return true;
  }
  bool Int(long* out) {
    size_t save = i_;
    std::string_view a;
    if (!Atom(&a)) {
      return false;
    }
    auto [p, ec] = std::from_chars(a.data(), a.data() + a.size(), *out);
    if (ec != std::errc() || p != a.data() + a.size()) {
      i_ = save;
      return false;
    }
    return true;
  }
  // Skips one atom or one balanced list.
  bool Skip() {
    if (PeekOpen()) {
      int depth = 0;
      for (; i_ < s_.size(); ++i_) {
        if (s_[i_] == '(') {
          ++depth;
        } else if (s_[i_] == ')' && --depth == 0) {
          ++i_;
          return true;
        }
      }
      return false;
    }
    std::string_view a;
    return Atom(&a);
  }
  size_t position() const { return i_; }

  static bool ParseDouble(std::string_view a, double* out) {
    auto [p, ec] = std::from_chars(a.data(), a.data() + a.size(), *out);
    return ec == std::errc() && p == a.data() + a.size();
  }

 private:
  static bool IsSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\0';
  }
  void SkipSpace() {
    while (i_ < s_.size() && IsSpace(s_[i_])) {
      ++i_;
    }
  }
  bool Expect(char c) {
    SkipSpace();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }

  std::string_view s_;
  size_t i_ = 0;
};

}  // namespace kickoff

#endif  // KICKOFF_CORE_SEXP_H_
