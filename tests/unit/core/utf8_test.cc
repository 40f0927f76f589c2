#include "core/utf8.h"

#include <gtest/gtest.h>

namespace kickoff {
namespace {

const std::string kFffd = "\xEF\xBF\xBD";

TEST(Utf8Test, KeepsWellFormedTextAndReplacesEveryBadByte) {
  EXPECT_EQ(ValidUtf8("plain ascii"), "plain ascii");
  EXPECT_EQ(ValidUtf8("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"),
            "caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80");
  EXPECT_EQ(ValidUtf8("caf\xE9"), "caf" + kFffd);                           // Latin-1
  EXPECT_EQ(ValidUtf8("\x80x"), kFffd + "x");                               // a stray continuation
  EXPECT_EQ(ValidUtf8("\xC0\xAF"), kFffd + kFffd);                          // overlong '/'
  EXPECT_EQ(ValidUtf8("\xED\xA0\x80"), kFffd + kFffd + kFffd);              // a surrogate
  EXPECT_EQ(ValidUtf8("\xF4\x90\x80\x80"), kFffd + kFffd + kFffd + kFffd);  // above U+10FFFF
  EXPECT_EQ(ValidUtf8("ab\xE2\x82"), "ab" + kFffd + kFffd);                 // cut short
  EXPECT_EQ(ValidUtf8(std::string("a\0b", 3)), std::string("a\0b", 3));
}

TEST(Utf8Test, CutsOnCharacterBoundaries) {
  const std::string e = "\xC3\xA9";     // two bytes
  const std::string text = e + e + e;   // 6 bytes
  EXPECT_EQ(Utf8Tail(text, 5), e + e);  // the cut character's last byte is left out
  EXPECT_EQ(Utf8Tail(text, 4), e + e);
  EXPECT_EQ(Utf8Tail(text, 10), text);
  EXPECT_EQ(Utf8Head(text, 5), e + e);
  EXPECT_EQ(Utf8Head(text, 1), "");
  EXPECT_EQ(Utf8Head("abc", 2), "ab");
}

TEST(Utf8Test, DumpingJsonWithBadBytesNeverThrows) {
  nlohmann::json j = {{"tail", "\xFF\xFE oops"}};
  EXPECT_THROW((void)j.dump(), nlohmann::json::type_error);
  EXPECT_EQ(DumpJson(j), "{\"tail\":\"" + kFffd + kFffd + " oops\"}");
}

}  // namespace
}  // namespace kickoff
