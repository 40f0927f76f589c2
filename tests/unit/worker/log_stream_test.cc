#include "worker/log_stream.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "analysis/line_reader.h"
#include "analysis/match_summary.h"
#include "tests/support/rcg_builder.h"
#include "tests/support/temp_dir.h"

namespace kickoff::worker {
namespace {

using kickoff::testing::RcgBuilder;
using kickoff::testing::TempDir;

std::string Gunzip(const std::string& path) {
  auto in = analysis::LineReader::Open(path);
  std::string all, line;
  bool complete;
  while ((*in)->Next(&line, &complete)) {
    all += line + (complete ? "\n" : "");
  }
  return all;
}

std::string Log() {
  RcgBuilder b(6, "CYRUS2018", "HELIOS2017");
  b.PlayMode("play_on");
  for (int i = 0; i < 40; ++i) {
    b.Ball(i, 0);
    b.AtBall(RcgBuilder::L(5));
    if (i % 3 == 0) {
      b.Kick(RcgBuilder::L(5));
    }
    b.Show();
  }
  b.Score(1, 0);
  b.Line("(msg 41 1 \"(result 202601010000 CYRUS2018_1-vs-HELIOS2017_0)\")");
  return b.text();
}

TEST(LogStreamTest, StreamsAGrowingLogThroughItsRename) {
  TempDir dir;
  const std::string text = Log();
  const std::string running = dir.File("incomplete.rcg");
  const std::string final_path = dir.File("202601010000-CYRUS2018_1-vs-HELIOS2017_0.rcg");
  analysis::SummaryBuilder summary;
  LogStream s(running, dir.File("game.rcg.gz"), &summary);
  s.Pump();  // nothing yet
  EXPECT_FALSE(s.started());
  std::FILE* f = std::fopen(running.c_str(), "wb");
  // Written in pieces that cut lines in the middle, pumped in between.
  for (size_t at = 0; at < text.size(); at += 997) {
    std::fwrite(text.data() + at, 1, std::min<size_t>(997, text.size() - at), f);
    std::fflush(f);
    s.Pump();
  }
  std::fclose(f);
  std::filesystem::rename(running, final_path);
  ASSERT_TRUE(s.Finish(final_path).ok());
  EXPECT_EQ(s.bytes(), static_cast<int64_t>(text.size()));
  EXPECT_EQ(Gunzip(dir.File("game.rcg.gz")), text);
  auto whole = analysis::SummarizeRcg(final_path);
  ASSERT_TRUE(whole.ok());
  const analysis::MatchSummary& a = summary.summary();
  EXPECT_EQ(a.version, 6);
  EXPECT_EQ(a.shows, whole->shows);
  EXPECT_EQ(a.left_score, 1);
  EXPECT_EQ(a.left_name, whole->left_name);
  EXPECT_EQ(a.kicks, whole->kicks);
  EXPECT_EQ(a.present_at_end, whole->present_at_end);
  EXPECT_EQ(a.damaged_lines, 0);
}

TEST(LogStreamTest, AnotherFinalFileOrAShortReadIsRefused) {
  TempDir dir;
  const std::string running = dir.Write("incomplete.rcl", "0,0\tRecv A_1: (init A)\n");
  LogStream s(running, dir.File("text.rcl.gz"), nullptr);
  s.Pump();
  EXPECT_TRUE(s.started());
  const std::string other = dir.Write("other.rcl", "0,0\tRecv A_1: (init A)\n");
  EXPECT_EQ(s.Finish(other).code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(
      std::filesystem::exists(dir.File("text.rcl.gz")));  // no half copy left for the caller

  LogStream never(dir.File("incomplete.rcg"), dir.File("x.gz"), nullptr);
  EXPECT_EQ(never.Finish(dir.File("incomplete.rcg")).code(), StatusCode::kNotFound);
}

TEST(LogStreamTest, ACutLastLineIsDamage) {
  TempDir dir;
  std::string text = Log();
  text += "(show 99 ((b) 0 0";  // the server was killed in the middle of a line
  const std::string running = dir.Write("incomplete.rcg", text);
  analysis::SummaryBuilder summary;
  LogStream s(running, dir.File("game.rcg.gz"), &summary);
  s.Pump();
  ASSERT_TRUE(s.Finish(running).ok());
  EXPECT_EQ(summary.summary().damaged_lines, 1);
  EXPECT_NE(summary.summary().first_damage.find("truncated last line"), std::string::npos);
  EXPECT_EQ(Gunzip(dir.File("game.rcg.gz")), text);
}

}  // namespace
}  // namespace kickoff::worker
