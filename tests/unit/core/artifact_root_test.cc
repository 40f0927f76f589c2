#include "core/artifact_root.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/temp_dir.h"

namespace kickoff::artifact_root {
namespace {

TEST(ArtifactRootTest, PathsOfTheLayoutReadBackAndNothingElseDoes) {
  EXPECT_EQ(PathOf(3, 17, "17-2-ab", "game.rcg.gz"), "b3/t17/17-2-ab/game.rcg.gz");
  std::optional<Parsed> p = Parse("b3/t17/17-2-ab/game.rcg.gz");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->batch, 3);
  EXPECT_EQ(p->task, 17);
  EXPECT_EQ(p->attempt_id, "17-2-ab");
  EXPECT_EQ(p->name, "game.rcg.gz");
  for (const char* bad :
       {"", "b3/t17/a", "b3/t17/a/n/x", "/b3/t17/a/n", "b3/t17/../n", "b3/t17/a/..", "b0/t1/a/n",
        "b03/t1/a/n", "b-3/t1/a/n", "x3/t1/a/n", "b3/17/a/n", "b3/t17/a/.hidden",
        "b99999999999999999999/t1/a/n", "b3//a/n", "b3/t17/a/n/"}) {
    EXPECT_FALSE(Parse(bad).has_value()) << bad;
  }
}

TEST(ArtifactRootTest, TheIdIsMadeOnceAndABadOneIsRefused) {
  kickoff::testing::TempDir dir;
  const std::string root = dir.File("root/deeper");
  EXPECT_EQ(ReadId(root).status().code(), StatusCode::kNotFound);
  Result<std::string> id = OpenOrCreate(root);
  ASSERT_TRUE(id.ok()) << id.status().ToString();
  EXPECT_EQ(id->size(), 32u);
  EXPECT_EQ(OpenOrCreate(root).value(), *id);
  EXPECT_EQ(ReadId(root).value(), *id);
  std::ofstream(root + "/.kickoff-root") << "not an id\n";
  EXPECT_EQ(ReadId(root).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(OpenOrCreate(root).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace kickoff::artifact_root
