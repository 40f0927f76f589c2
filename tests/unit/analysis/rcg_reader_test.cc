#include "analysis/rcg_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <vector>

#include "analysis/match_summary.h"
#include "tests/support/temp_dir.h"

namespace kickoff::analysis {
namespace {

using kickoff::testing::SharedData;
using kickoff::testing::SourcePath;
using ::testing::HasSubstr;

struct Recorder : RcgHandler {
  int version = 0;
  std::vector<RcgShow> shows;
  std::vector<std::pair<int, std::string>> modes;
  std::vector<RcgTeam> teams;
  std::vector<std::string> msgs;
  std::vector<std::pair<int64_t, std::string>> damage;
  std::map<std::string, std::string> server;
  int player_types = 0;
  void OnHeader(int v) override { version = v; }
  void OnServerParam(const std::map<std::string, std::string>& p) override { server = p; }
  void OnPlayerType(int, const std::map<std::string, std::string>&) override { ++player_types; }
  void OnShow(const RcgShow& s) override { shows.push_back(s); }
  void OnPlayMode(int t, std::string_view m) override { modes.emplace_back(t, std::string(m)); }
  void OnTeam(const RcgTeam& t) override { teams.push_back(t); }
  void OnMsg(int, int, std::string_view text) override { msgs.emplace_back(text); }
  void OnDamage(int64_t line, std::string_view what) override {
    damage.emplace_back(line, std::string(what));
  }
};

std::string Fixture(const std::string& name) { return SourcePath("tests/fixtures/rcg/" + name); }

TEST(RcgReaderTest, ReadsEveryRecordTypeOfVersion5) {
  Recorder r;
  ASSERT_TRUE(ReadRcg(Fixture("v5_small.rcg"), r).ok());
  EXPECT_EQ(r.version, 5);
  EXPECT_EQ(r.server["ball_size"], "0.085");
  EXPECT_EQ(r.server["team_l_start"], "");
  EXPECT_EQ(r.player_types, 1);
  ASSERT_EQ(r.shows.size(), 2u);
  const RcgPlayer& l10 = r.shows[0].players[9];
  EXPECT_EQ(l10.side, 'l');
  EXPECT_EQ(l10.unum, 10);
  EXPECT_FALSE(l10.present());  // disabled: state 0
  EXPECT_EQ(l10.x, -30);
  const RcgPlayer& r11 = r.shows[1].players[21];
  EXPECT_EQ(r11.state, 0x3u);
  EXPECT_EQ(r11.type, 12);
  EXPECT_DOUBLE_EQ(r11.x, 0.6292);
  EXPECT_EQ(r11.counters[kRcgKick], 2);
  EXPECT_EQ(r11.counters[kRcgTackle], 1);
  EXPECT_DOUBLE_EQ(r11.capacity, 129349);
  EXPECT_EQ(r.shows[1].players[0].neck, 0);  // with a point-to target before (v ...)
  EXPECT_EQ(r.shows[1].player_count, 3);
  EXPECT_EQ(r.modes.back(), (std::pair<int, std::string>{296, "goal_r"}));
  EXPECT_EQ(r.teams.back().right_score, 1);
  EXPECT_EQ(r.msgs.back(), "(result 201901101729 CYRUS_0-vs-HELIOS2018_1)");
  EXPECT_TRUE(r.damage.empty());
}

TEST(RcgReaderTest, VersionSixWithPenalties) {
  Result<MatchSummary> s = SummarizeRcg(Fixture("v6_penalties.rcg"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->version, 6);
  EXPECT_EQ(s->left_score, 4);
  EXPECT_EQ(s->right_score, 4);
  EXPECT_TRUE(s->has_penalties);
  EXPECT_EQ(s->left_pen_scored, 5);
  EXPECT_EQ(s->left_pen_taken, 8);
  EXPECT_EQ(s->right_pen_scored, 6);
  EXPECT_EQ(s->right_pen_taken, 8);
  EXPECT_TRUE(s->time_over);
  EXPECT_EQ(s->kicks[1], 1);
  EXPECT_EQ(s->catches[0], 1);
}

// The server clears only the STAND bit of a player it disables and keeps its
// cards: a booked player that crashed shows 0x40000, a sent-off one 0x80100.
TEST(RcgReaderTest, ABookedPlayerThatCrashedIsMissingAndASentOffOneIsNot) {
  testing::TempDir dir;
  const std::string p = " 0 0 0 0 0 0 (v h 90) (s 8000 1 1 130600) (c 0 0 0 0 1 0 0 0 0 0 0))";
  const std::string log =
      "ULG6\n(playmode 1 play_on)\n"
      "(show 1 ((b) 0 0 0 0) ((l 1) 0 0x9" +
      p + " ((l 2) 0 0x40001" + p + " ((r 1) 0 0x9" + p + " ((r 2) 0 0x1" + p +
      ")\n"
      "(show 2 ((b) 0 0 0 0) ((l 1) 0 0x9" +
      p + " ((l 2) 0 0x40000" + p + " ((r 1) 0 0x9" + p + " ((r 2) 0 0x80100" + p + ")\n";
  Recorder r;
  ASSERT_TRUE(ReadRcg(dir.Write("cards.rcg", log), r, {.strict = true}).ok());
  ASSERT_EQ(r.shows.size(), 2u);
  const RcgPlayer& booked = r.shows[1].players[1];
  EXPECT_EQ(booked.state, 0x40000u);
  EXPECT_FALSE(booked.present());
  EXPECT_FALSE(booked.sent_off());
  const RcgPlayer& sent_off = r.shows[1].players[12];
  EXPECT_FALSE(sent_off.present());
  EXPECT_TRUE(sent_off.sent_off());
  EXPECT_TRUE(r.shows[0].players[1].present());

  Result<MatchSummary> s = SummarizeRcg(dir.File("cards.rcg"));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->present_at_start, (std::array<int, 2>{2, 2}));
  EXPECT_EQ(s->present_at_end, (std::array<int, 2>{1, 2}));  // the red card still counts
}

TEST(RcgReaderTest, DamageIsReportedWithLineNumbersAndReadingGoesOn) {
  Recorder r;
  ASSERT_TRUE(ReadRcg(Fixture("v4_damaged.rcg"), r).ok());
  EXPECT_EQ(r.version, 4);
  ASSERT_EQ(r.damage.size(), 2u);
  EXPECT_EQ(r.damage[0].first, 6);
  EXPECT_THAT(r.damage[0].second, HasSubstr("show 2: bad player 1"));
  EXPECT_EQ(r.damage[1].first, 7);
  EXPECT_EQ(r.shows.size(), 2u);  // shows 1 and 4
  EXPECT_EQ(r.teams.back().left_score, 1);

  Recorder strict;
  Status s = ReadRcg(Fixture("v4_damaged.rcg"), strict, {.strict = true});
  EXPECT_EQ(s.code(), StatusCode::kCorruption);
  EXPECT_THAT(s.message(), HasSubstr("v4_damaged.rcg:6: show 2: bad player 1"));
  EXPECT_EQ(strict.shows.size(), 1u);
}

TEST(RcgReaderTest, RefusesWhatIsNotATextLog) {
  testing::TempDir dir;
  Recorder r;
  Status s = ReadRcg(dir.Write("x.rcg", "[{\"version\":\"19.0.0\"}]\n"), r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("x.rcg:1: not a text game log"));
  EXPECT_EQ(ReadRcg(dir.File("missing.rcg"), r).code(), StatusCode::kNotFound);
}

TEST(RcgReaderTest, GzipAndTruncatedGzip) {
  testing::TempDir dir;
  std::string text = kickoff::testing::ReadFile(Fixture("v5_small.rcg"));
  std::string gz = dir.File("a.rcg.gz");
  gzFile f = gzopen(gz.c_str(), "wb6");
  gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
  gzclose(f);
  Recorder r;
  ASSERT_TRUE(ReadRcg(gz, r).ok());
  EXPECT_EQ(r.shows.size(), 2u);
  // Cut the stream in the middle: the readable part is read, the end is damage.
  std::string bytes = kickoff::testing::ReadFile(gz);
  std::string cut = dir.Write("cut.rcg.gz", bytes.substr(0, bytes.size() * 2 / 3));
  Recorder c;
  ASSERT_TRUE(ReadRcg(cut, c).ok());
  EXPECT_FALSE(c.damage.empty());
  EXPECT_LE(c.shows.size(), 2u);
}

TEST(RcgReaderTest, RealVersion6MatchOfRcssserver19) {
  std::string path = SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz");
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "no real logs at " << path;
  }
  SummaryBuilder b;
  ASSERT_TRUE(ReadRcg(path, b, {.strict = true}).ok());
  const MatchSummary& s = b.summary();
  EXPECT_EQ(s.version, 6);
  EXPECT_EQ(s.shows, 6729);
  EXPECT_EQ(s.left_name, "LEFT");
  EXPECT_EQ(s.right_name, "RIGHT");
  EXPECT_EQ(s.left_score, 1);
  EXPECT_EQ(s.right_score, 4);
  EXPECT_EQ(s.kicks[0] + s.kicks[1], 1321);
  EXPECT_EQ(s.present_at_start, (std::array<int, 2>{11, 11}));
  EXPECT_EQ(s.present_at_end, (std::array<int, 2>{11, 11}));
  EXPECT_TRUE(s.time_over);
  EXPECT_EQ(s.last_time, 6000);
}

TEST(RcgReaderTest, RealVersion5LogOfRcssserver15) {
  std::string path = SharedData("20190314135110-CYRUS_0-vs-HELIOS2018_1.rcg.gz");
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "no real logs at " << path;
  }
  SummaryBuilder b;
  Status st = ReadRcg(path, b);
  ASSERT_TRUE(st.ok()) << st.ToString();
  const MatchSummary& s = b.summary();
  EXPECT_EQ(s.version, 5);
  EXPECT_EQ(s.left_name, "CYRUS");
  EXPECT_EQ(s.left_score, 0);
  EXPECT_EQ(s.right_score, 1);
  EXPECT_FALSE(s.time_over);
  EXPECT_LE(s.last_time, 485);
}

}  // namespace
}  // namespace kickoff::analysis
