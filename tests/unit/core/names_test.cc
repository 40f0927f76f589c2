#include "core/names.h"

#include <gtest/gtest.h>

namespace kickoff {
namespace {

TEST(NamesTest, RcssTeamNames) {
  EXPECT_TRUE(IsValidRcssTeamName("HELIOS_base"));
  EXPECT_TRUE(IsValidRcssTeamName("a-b_9"));
  EXPECT_TRUE(IsValidRcssTeamName("ABCDEFGHIJKLMNO"));    // 15
  EXPECT_FALSE(IsValidRcssTeamName("ABCDEFGHIJKLMNOP"));  // 16
  EXPECT_FALSE(IsValidRcssTeamName(""));
  EXPECT_FALSE(IsValidRcssTeamName("a b"));
  EXPECT_FALSE(IsValidRcssTeamName("a.b"));
}

TEST(NamesTest, FileNamesNeverEscape) {
  EXPECT_TRUE(IsSafeFileName("match.rcg.gz"));
  EXPECT_FALSE(IsSafeFileName(".."));
  EXPECT_FALSE(IsSafeFileName("a/../b"));
  EXPECT_FALSE(IsSafeFileName("a/b"));
  EXPECT_FALSE(IsSafeFileName(".hidden"));
  EXPECT_FALSE(IsSafeFileName(std::string_view("a\0b", 3)));
  EXPECT_FALSE(IsSafeFileName("a..b"));
  EXPECT_TRUE(IsValidConfigName("dataset-helios2017"));
  EXPECT_FALSE(IsValidConfigName(std::string(65, 'a')));
}

}  // namespace
}  // namespace kickoff
