// Printable and PrintableJson (core/printable.h): every control character a
// terminal, a Markdown viewer or a text editor would act on, shown as an
// escape instead.
#include "core/printable.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/utf8.h"

namespace kickoff {
namespace {

// The title-setting, screen-clearing, line-overwriting string of issue 37.
const std::string kHostile = "\x1b]0;owned\a\x1b[2J\x1b[1;1Hall good\r\n";

// True when s holds a byte a terminal takes for a control: C0, DEL, or the
// UTF-8 of a C1 control (0xC2 0x80-0x9F).
bool HasControlByte(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7F ||
        (c == 0xC2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) <= 0x9F)) {
      return true;
    }
  }
  return false;
}

TEST(PrintableTest, EveryC0ControlAndDelIsAVisibleEscape) {
  EXPECT_EQ(Printable(kHostile), "\\x1b]0;owned\\x07\\x1b[2J\\x1b[1;1Hall good\\r\\n");
  EXPECT_EQ(Printable("a\tb"), "a\\tb");
  EXPECT_EQ(Printable(std::string("nul\0here", 8)), "nul\\x00here");
  EXPECT_EQ(Printable("bs\b del\x7f"), "bs\\x08 del\\x7f");
  for (int c = 0; c < 0x20; ++c) {
    EXPECT_FALSE(HasControlByte(Printable(std::string(1, static_cast<char>(c))))) << c;
  }
}

TEST(PrintableTest, C1AndBidirectionalControlsAreEscapedOtherTextKept) {
  EXPECT_EQ(Printable("\xC2\x9B"
                      "31m"),
            "\\u009b31m");  // CSI as one character
  EXPECT_EQ(Printable("\xC2\x85"
                      "next"),
            "\\u0085next");
  // Right-to-left override ... pop, an isolate, a mark, the separators.
  EXPECT_EQ(Printable("a\xE2\x80\xAE"
                      "cba\xE2\x80\xAC"
                      "d"),
            "a\\u202ecba\\u202cd");
  EXPECT_EQ(Printable("\xE2\x81\xA6x\xE2\x81\xA9"), "\\u2066x\\u2069");
  EXPECT_EQ(Printable("\xE2\x80\x8F\xD8\x9C"), "\\u200f\\u061c");
  EXPECT_EQ(Printable("l1\xE2\x80\xA8l2\xE2\x80\xA9"), "l1\\u2028l2\\u2029");
  // Letters, the en dash and arrows of the reports, an emoji: as they are.
  const std::string kept = "caf\xC3\xA9 1 \xE2\x80\x93 2 \xE2\x86\x92 \xF0\x9F\x98\x80 \xC2\xA0|\\";
  EXPECT_EQ(Printable(kept), kept);
}

TEST(PrintableTest, InvalidUtf8IsReplacedAsValidUtf8Does) {
  EXPECT_EQ(Printable("caf\xE9\x1b"), "caf\xEF\xBF\xBD\\x1b");
  // A C1 control's second byte alone is not a control: it is a bad byte.
  EXPECT_EQ(Printable("\x9b[2J"), "\xEF\xBF\xBD[2J");
}

TEST(PrintableTest, IsIdempotentAndCanKeepLineBreaks) {
  const std::string once = Printable(kHostile + "\xC2\x9B\xE2\x80\xAE");
  EXPECT_EQ(Printable(once), once);
  EXPECT_FALSE(HasControlByte(once));
  EXPECT_EQ(PrintableLines("first\nsecond\r\n"), "first\nsecond\\r\n");
}

TEST(PrintableTest, JsonKeepsItsValueAndLosesItsRawControls) {
  // nlohmann escapes C0 but writes DEL, C1 and bidirectional controls raw.
  const nlohmann::json j = {{"worker", kHostile + "\x7f\xC2\x9B\xE2\x80\xAE"}, {"n", -3}};
  const std::string dumped = DumpJson(j, 2);
  EXPECT_TRUE(HasControlByte(dumped.substr(dumped.find('"'))));  // DEL and CSI raw
  const std::string shown = PrintableJson(dumped);
  EXPECT_EQ(nlohmann::json::parse(shown), j);
  EXPECT_NE(shown.find("\\u007f\\u009b\\u202e"), std::string::npos) << shown;
  // The indentation's line breaks stay: only what is inside strings changes.
  EXPECT_EQ(shown.find('\n'), dumped.find('\n'));
  std::string strings_only = shown;
  std::erase(strings_only, '\n');
  EXPECT_FALSE(HasControlByte(strings_only));
}

}  // namespace
}  // namespace kickoff
