// The librcsc kit's features (integrations/librcsc/kickoff_features.h)
// against the extractor's (analysis/pass_features.h through MakeSample), on
// the states of real rcssserver logs of ../shared/data: every play_on record
// with a holder and every pass sample, as the agents of both sides would see
// it, and again with some players taken off the pitch. Every column of every
// row must be equal.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/pass_detector.h"
#include "analysis/pass_features.h"
#include "analysis/possession_detector.h"
#include "analysis/rcg_reader.h"
#include "integrations/librcsc/kickoff_features.h"
#include "tests/support/temp_dir.h"

namespace kickoff_librcsc {
namespace {

using kickoff::analysis::LogContext;
using kickoff::analysis::PassDetector;
using kickoff::analysis::PassSample;
using kickoff::analysis::RcgShow;

// The spec's feature groups by column range [begin, end).
struct Group {
  const char* name;
  size_t begin, end;
};
constexpr std::array<Group, 9> kGroups = {{{"L ball", 0, 4},
                                           {"L player positions", 4, 48},
                                           {"L player velocities", 48, 92},
                                           {"M ball-point", 92, 110},
                                           {"M ball-player", 110, 154},
                                           {"M player-point", 154, 352},
                                           {"H free angle", 352, 363},
                                           {"H min teammate dist", 363, 374},
                                           {"H min opponent dist", 374, 385}}};

// The world an agent of `side` ('l' or 'r') has of show: its team is
// "ours", in librcsc's frame (the agent's team attacks +x: a right-side
// agent sees the log turned by 180°), kickable areas from the log's types.
WorldSnapshot AgentView(const RcgShow& show, char side, const LogContext& log) {
  const double s = side == 'r' ? -1.0 : 1.0;
  WorldSnapshot w;
  w.ball = {s * show.ball_x, s * show.ball_y, s * show.ball_vx, s * show.ball_vy};
  const size_t own = side == 'r' ? 11 : 0;
  for (size_t i = 0; i < 11; ++i) {
    for (auto [from, to] :
         {std::pair{own + i, &w.ours[i]}, std::pair{11 - own + i, &w.theirs[i]}}) {
      const auto& p = show.players[from];
      to->known = p.present();
      to->x = s * p.x;
      to->y = s * p.y;
      to->vx = s * p.vx;
      to->vy = s * p.vy;
      to->kickable_area = log.KickableArea(p.type);
    }
  }
  return w;
}

// The holder index (0-21, l1..r11) of an agent's holder.
size_t LogIndex(const Holder& h, char side) {
  const bool left = (h.team == Team::kOurs) == (side == 'l');
  return (left ? 0 : 11) + static_cast<size_t>(h.unum - 1);
}

// Reads a log, keeping its play_on shows and its pass samples with their
// record t.
class Recorder : public kickoff::analysis::RcgHandler {
 public:
  Recorder() : detector_([this](const PassSample& s) { OnSample(s); }) {}

  void OnServerParam(const std::map<std::string, std::string>& p) override {
    log.OnServerParam(p);
    detector_.OnServerParam(p);
  }
  void OnPlayerType(int id, const std::map<std::string, std::string>& p) override {
    log.OnPlayerType(id, p);
    detector_.OnPlayerType(id, p);
  }
  void OnTeam(const kickoff::analysis::RcgTeam& t) override {
    log.OnTeam(t);
    detector_.OnTeam(t);
  }
  void OnPlayMode(int time, std::string_view mode) override {
    play_on_ = mode == "play_on";
    detector_.OnPlayMode(time, mode);
  }
  void OnShow(const RcgShow& show) override {
    if (play_on_) {
      play_on.push_back(show);
      last_by_time_[show.time] = show;
    }
    detector_.OnShow(show);
  }

  LogContext log;
  std::vector<RcgShow> play_on;
  std::vector<std::pair<RcgShow, PassSample>> passes;

 private:
  // The sample's record t is the latest play_on show of its cycle (time
  // grows within a segment, and the detector reports before a later segment
  // can reuse the cycle).
  void OnSample(const PassSample& s) { passes.emplace_back(last_by_time_.at(s.cycle), s); }

  PassDetector detector_;
  bool play_on_ = false;
  std::map<int, RcgShow> last_by_time_;
};

struct Comparison {
  int64_t rows = 0;
  int64_t holder_checks = 0;
  std::array<double, kGroups.size()> max_diff{};
  int64_t unequal_values = 0;

  void Add(const kickoff::analysis::FeatureVector& want, const Features& got) {
    ++rows;
    for (size_t g = 0; g < kGroups.size(); ++g) {
      for (size_t i = kGroups[g].begin; i < kGroups[g].end; ++i) {
        const double d = std::fabs(want[i] - got[i]);
        max_diff[g] = std::max(max_diff[g], d);
        unequal_values += want[i] == got[i] ? 0 : 1;
      }
    }
  }
  void Print(const char* what) const {
    std::printf("[kit features] %s: %lld rows x 385 columns, %lld holders, %lld unequal values\n",
                what, static_cast<long long>(rows), static_cast<long long>(holder_checks),
                static_cast<long long>(unequal_values));
    for (size_t g = 0; g < kGroups.size(); ++g) {
      std::printf("[kit features]   %-20s largest difference %g\n", kGroups[g].name, max_diff[g]);
    }
  }
};

// The kit's features of show for the holder at log index holder, seen from
// both sides, against the extractor's.
void CompareShow(const RcgShow& show, size_t holder, const LogContext& log,
                 const kickoff::analysis::FeatureVector& want, Comparison* c) {
  for (char side : {'l', 'r'}) {
    const WorldSnapshot w = AgentView(show, side, log);
    const bool ours = (holder < 11) == (side == 'l');
    Features got{};
    ComputeFeatures(w, ours ? Team::kOurs : Team::kTheirs, &got);
    c->Add(want, got);
  }
}

// Every play_on show with a holder: the kit's holder and features equal
// the extractor's, from both sides.
void CompareHeldShows(const std::vector<RcgShow>& shows, const LogContext& log, Comparison* c) {
  for (const RcgShow& show : shows) {
    const std::optional<size_t> want = kickoff::analysis::HolderOf(show, log);
    for (char side : {'l', 'r'}) {
      const std::optional<Holder> got = FindHolder(AgentView(show, side, log), side == 'l');
      ASSERT_EQ(want.has_value(), got.has_value()) << "cycle " << show.time << " side " << side;
      if (want) {
        ASSERT_EQ(*want, LogIndex(*got, side)) << "cycle " << show.time << " side " << side;
      }
      ++c->holder_checks;
    }
    if (want) {
      CompareShow(show, *want, log, kickoff::analysis::MakeSample(show, *want, *want, log).features,
                  c);
    }
  }
}

// Some players off the pitch (state 0): a rotating choice of about a fifth.
RcgShow WithSomeMissing(RcgShow show) {
  for (size_t i = 0; i < show.players.size(); ++i) {
    if ((static_cast<size_t>(show.time) + i) % 5 == 0) {
      show.players[i].state = 0;
    }
  }
  return show;
}

void CompareLog(const std::string& name, int64_t min_rows) {
  const std::string path = kickoff::testing::SharedData(name);
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << path << " is not here (../shared/data is not next to this checkout)";
  }
  Recorder r;
  ASSERT_TRUE(kickoff::analysis::ReadRcg(path, r, {.strict = true}).ok());
  ASSERT_FALSE(r.passes.empty());

  Comparison held, passes, missing;
  CompareHeldShows(r.play_on, r.log, &held);
  for (const auto& [show, sample] : r.passes) {
    CompareShow(show, static_cast<size_t>(sample.side == 'l' ? 0 : 11) + sample.passer - 1, r.log,
                sample.features, &passes);
  }
  std::vector<RcgShow> thinned;
  for (const RcgShow& show : r.play_on) {
    thinned.push_back(WithSomeMissing(show));
  }
  CompareHeldShows(thinned, r.log, &missing);

  held.Print((name + ", play_on records with a holder").c_str());
  passes.Print((name + ", pass samples").c_str());
  missing.Print((name + ", held records with a fifth of the players off").c_str());
  EXPECT_GE(held.rows, min_rows);
  EXPECT_EQ(passes.rows, 2 * static_cast<int64_t>(r.passes.size()));
  EXPECT_GE(missing.rows, min_rows / 2);
  for (const Comparison* c : {&held, &passes, &missing}) {
    EXPECT_EQ(c->unequal_values, 0);
  }
}

TEST(KitFeaturesTest, EqualTheExtractorsOnAnRcssserver19Log) {
  // 6729 shows of helios-base against itself: 1749 held play_on records.
  CompareLog("20261214023140-LEFT_1-vs-RIGHT_4.rcg.gz", 3000);
}

TEST(KitFeaturesTest, EqualTheExtractorsOnAnRcssserver15Log) {
  CompareLog("20190314135110-CYRUS_0-vs-HELIOS2018_1.rcg.gz", 200);
}

TEST(KitFeaturesTest, ColumnNamesAreTheShardsColumns) {
  const auto& want = kickoff::analysis::FeatureNames();
  const auto& got = FeatureNames();
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i], want[i]) << "column " << i;
  }
  EXPECT_EQ(FeatureCount(Level::kLow), 92);
  EXPECT_EQ(FeatureCount(Level::kMid), 352);
  EXPECT_EQ(FeatureCount(Level::kHigh), 385);
  EXPECT_EQ(ParseLevel("mid"), Level::kMid);
  EXPECT_EQ(ParseLevel("High"), std::nullopt);
}

// dataset-spec.md §7.7 and §7.8, and the frame of a holder of theirs.
TEST(KitFeaturesTest, SpecSpotChecksAndTheirHoldersFrame) {
  WorldSnapshot w;
  w.ours[0] = {true, 10, 0, 0, 0};
  w.theirs[0] = {true, 5, 5, 0, 0};
  Features f{};
  ComputeFeatures(w, Team::kOurs, &f);
  EXPECT_EQ(f[92], 0.0);
  EXPECT_DOUBLE_EQ(f[93], 52.5 / 123);
  EXPECT_DOUBLE_EQ(f[102], 0.5);
  EXPECT_DOUBLE_EQ(f[103], 1.0);
  EXPECT_DOUBLE_EQ(f[352], 0.25);
  EXPECT_EQ(f[353], kMissingValue);  // tm02 is missing
  w.theirs[0] = {true, 20, 5, 0, 0};
  ComputeFeatures(w, Team::kOurs, &f);
  EXPECT_DOUBLE_EQ(f[352], 1.0);
  // For their holder, their player 1 is tm01, turned: (20, 5) -> (-20, -5).
  w.ours[0].vx = 1.5;
  ComputeFeatures(w, Team::kTheirs, &f);
  EXPECT_DOUBLE_EQ(f[4], (-20 + 52.5) / 105);
  EXPECT_DOUBLE_EQ(f[5], (-5 + 34.0) / 68);
  EXPECT_DOUBLE_EQ(f[26], (-10 + 52.5) / 105);  // op01, ours' 1
  EXPECT_DOUBLE_EQ(f[70], 0.0);                 // op01_vx: -1.5 -> npv = 0
}

TEST(KitFeaturesTest, FindHolderTakesTheLeftTeamFirstAndNoSlack) {
  WorldSnapshot w;
  w.ours[6] = {true, 1.0, 0, 0, 0, 1.085};
  w.theirs[2] = {true, -1.0, 0, 0, 0, 1.085};
  ASSERT_TRUE(FindHolder(w, true).has_value());
  EXPECT_EQ(FindHolder(w, true)->team, Team::kOurs);
  EXPECT_EQ(FindHolder(w, true)->unum, 7);
  EXPECT_EQ(FindHolder(w, false)->team, Team::kTheirs);
  EXPECT_EQ(FindHolder(w, false)->unum, 3);
  w.ours[6].x = 1.0851;
  w.theirs[2].known = false;
  EXPECT_FALSE(FindHolder(w, true).has_value());
}

}  // namespace
}  // namespace kickoff_librcsc
