#include "trainer/dataset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/dataset_writer.h"
#include "tests/support/rcg_builder.h"
#include "tests/support/temp_dir.h"

namespace kickoff::trainer {
namespace {

using kickoff::testing::RcgBuilder;
using kickoff::testing::TempDir;
using ::testing::HasSubstr;

// Two LEFT passes (5 -> 7 -> 9).
std::string TwoPasses() {
  RcgBuilder b;
  b.PlayMode("play_on");
  b.Ball(-10, 0);
  b.AtBall(RcgBuilder::L(5));
  b.Show();
  for (auto [from, to] : {std::pair{5, 7}, std::pair{7, 9}}) {
    b.Kick(RcgBuilder::L(from));
    b.Ball(b.player(RcgBuilder::L(to)).x - 3, b.player(RcgBuilder::L(to)).y, 1, 0);
    b.Show();
    b.AtBall(RcgBuilder::L(to));
    b.Show();
  }
  b.Kick(RcgBuilder::L(9));
  b.Show();
  return b.text();
}

TEST(DatasetTest, ReadsTheShardsTheWriterWrites) {
  TempDir dir;
  analysis::ExtractOptions o;
  o.out_dir = dir.File("shards");
  o.gzip = true;
  for (const char* name : {"m1.rcg", "m2.rcg"}) {
    auto r = analysis::ExtractLog(dir.Write(name, TwoPasses()), o);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->shards[0].samples, 2);
  }
  auto paths = FindShards(dir.File("shards"), "LEFT", FeatureLevel::kMid);
  ASSERT_TRUE(paths.ok());
  ASSERT_EQ(paths->size(), 2u);
  EXPECT_THAT((*paths)[0], ::testing::EndsWith("/m1.LEFT.mid.csv.gz"));
  EXPECT_TRUE(FindShards(dir.File("shards"), "RIGHT", FeatureLevel::kMid)->size() ==
              2);  // empty shards
  auto d = LoadShards(*paths, FeatureLevel::kMid);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->features, 352);
  EXPECT_EQ(d->rows(), 4);
  EXPECT_EQ(d->logs, (std::vector<std::string>{"m1", "m2"}));
  EXPECT_EQ(d->group, (std::vector<int>{0, 0, 1, 1}));
  EXPECT_EQ(d->label, (std::vector<int>{6, 8, 6, 8}));
  EXPECT_EQ(d->passer, (std::vector<int>{5, 7, 5, 7}));
  EXPECT_NEAR(d->row(0)[0], (-10 + 52.5) / 105, 1e-6);
}

TEST(DatasetTest, BadShardsNameTheFileAndLine) {
  TempDir dir;
  const std::string header = analysis::ShardHeader(FeatureLevel::kLow);
  std::string row = "m,1,l,A,B,5,0.5";
  for (int i = 0; i < 92; ++i) {
    row += ",0.5";
  }
  auto load = [&](const std::string& text) {
    return LoadShards({dir.Write("s.csv", text)}, FeatureLevel::kLow).status().message();
  };
  EXPECT_TRUE(
      LoadShards({dir.Write("ok.csv", header + "\n" + row + ",7,6\n")}, FeatureLevel::kLow).ok());
  EXPECT_THAT(load("a,b\n"), HasSubstr("s.csv:1: not a low shard"));
  EXPECT_THAT(LoadShards({dir.File("ok.csv")}, FeatureLevel::kMid).status().message(),
              HasSubstr("ok.csv:1: not a mid shard"));
  EXPECT_THAT(load(header + "\n" + row + ",7,6\n" + row + ",7\n"),
              HasSubstr("s.csv:3: 100 columns, expected 101"));
  EXPECT_THAT(load(header + "\n" + row + ",7,5\n"),
              HasSubstr("s.csv:2: bad passer, receiver or label"));
  EXPECT_THAT(load(header + "\n" + row + ",12,11\n"),
              HasSubstr("s.csv:2: bad passer, receiver or label"));
  std::string bad = row;
  bad.replace(bad.size() - 3, 3, "0.x");
  EXPECT_THAT(load(header + "\n" + bad + ",7,6\n"), HasSubstr("s.csv:2: column 99: not a number"));
  EXPECT_THAT(load(header + "\n" + row + ",7,6"),
              HasSubstr("s.csv:2: the file ends in the middle of a row"));
  EXPECT_EQ(LoadShards({}, FeatureLevel::kLow).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(FindShards(dir.File("none"), "A", FeatureLevel::kLow).status().code(),
            StatusCode::kNotFound);
}

TEST(DatasetTest, QuotedLogIds) {
  TempDir dir;
  std::string row = "\"a,\"\"b\"\"\",1,l,A,B,5,0.5";
  for (int i = 0; i < 92; ++i) {
    row += ",0.25";
  }
  auto d = LoadShards(
      {dir.Write("q.csv", analysis::ShardHeader(FeatureLevel::kLow) + "\n" + row + ",3,2\n")},
      FeatureLevel::kLow);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_EQ(d->logs[0], "a,\"b\"");
  EXPECT_EQ(d->label[0], 2);
}

}  // namespace
}  // namespace kickoff::trainer
