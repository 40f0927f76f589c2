#include "core/match_spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include "tests/support/temp_dir.h"

namespace kickoff {
namespace {

BatchSpec MakeBatch(const std::vector<std::pair<int64_t, bool>>& matchups) {
  BatchSpec b;
  b.name = "b";
  b.seed = 99;
  for (size_t i = 0; i < matchups.size(); ++i) {
    MatchupSpec m;
    m.left = "A" + std::to_string(i);
    m.right = "B" + std::to_string(i);
    m.rounds = matchups[i].first;
    m.swap_sides = matchups[i].second;
    b.matchups.push_back(m);
  }
  return b;
}

// Every prefix: each matchup within one match of its share, and with
// swap_sides each orientation within one of the other.
void ExpectBalanced(const BatchSpec& b) {
  std::vector<MatchSpec> ms = ExpandBatch(b);
  const int64_t total = b.MatchCount();
  ASSERT_EQ(static_cast<int64_t>(ms.size()), total);
  std::vector<int64_t> played(b.matchups.size(), 0);
  std::vector<int64_t> swapped(b.matchups.size(), 0);
  for (int64_t k = 0; k < total; ++k) {
    const MatchSpec& m = ms[static_cast<size_t>(k)];
    EXPECT_EQ(m.index, k);
    played[static_cast<size_t>(m.matchup)]++;
    swapped[static_cast<size_t>(m.matchup)] += m.swapped ? 1 : 0;
    for (size_t j = 0; j < b.matchups.size(); ++j) {
      double share = static_cast<double>(k + 1) * b.matchups[j].MatchCount() / total;
      EXPECT_LT(std::abs(played[j] - share), 1.0 + 1e-9) << "prefix " << k + 1 << " matchup " << j;
      int64_t straight = played[j] - swapped[j];
      if (b.matchups[j].swap_sides) {
        EXPECT_LE(std::abs(straight - swapped[j]), 1) << "prefix " << k + 1 << " matchup " << j;
      } else {
        EXPECT_EQ(swapped[j], 0);
      }
    }
  }
  for (size_t j = 0; j < b.matchups.size(); ++j) {
    EXPECT_EQ(played[j], b.matchups[j].MatchCount());
    if (b.matchups[j].swap_sides) {
      EXPECT_EQ(swapped[j], b.matchups[j].rounds);
    }
  }
}

TEST(MatchSpecTest, EqualMatchupsInterleave) {
  BatchSpec b = MakeBatch({{2, true}, {2, true}, {2, true}});
  std::vector<MatchSpec> ms = ExpandBatch(b);
  // Round robin over matchups, sides alternating within each.
  std::vector<std::pair<int64_t, bool>> got;
  for (const auto& m : ms) {
    got.emplace_back(m.matchup, m.swapped);
  }
  std::vector<std::pair<int64_t, bool>> want = {{0, false}, {1, false}, {2, false}, {0, true},
                                                {1, true},  {2, true},  {0, false}, {1, false},
                                                {2, false}, {0, true},  {1, true},  {2, true}};
  EXPECT_EQ(got, want);
  EXPECT_EQ(ms[3].left, "B0");
  EXPECT_EQ(ms[3].right, "A0");
  EXPECT_EQ(ms[3].round, 0);
  EXPECT_EQ(ms[6].round, 1);
  ExpectBalanced(b);
}

TEST(MatchSpecTest, UnequalMatchupsStayBalanced) {
  ExpectBalanced(MakeBatch({{7, true}, {1, false}, {13, false}, {3, true}}));
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<std::pair<int64_t, bool>> mus;
    int n = 1 + static_cast<int>(rng() % 6);
    for (int i = 0; i < n; ++i) {
      mus.emplace_back(1 + rng() % 20, rng() % 2 == 0);
    }
    ExpectBalanced(MakeBatch(mus));
  }
}

TEST(MatchSpecTest, ShippedBatchesAreBalanced) {
  for (const char* f : {"configs/matchups/demo.json", "configs/matchups/dataset-helios2017.json",
                        "configs/matchups/table3-cyrus2017-vs-cyrus2018.json"}) {  // one phase each
    Result<BatchSpec> b = LoadBatchSpec(testing::SourcePath(f));
    ASSERT_TRUE(b.ok()) << b.status().message();
    ExpectBalanced(*b);
  }
}

TEST(MatchSpecTest, MatchesAfterTrainingComeLastAndBalanced) {
  BatchSpec b = MakeBatch({{3, true}, {2, false}, {4, true}});
  b.matchups[1].after_training = true;
  b.matchups[2].after_training = true;
  std::vector<MatchSpec> ms = ExpandBatch(b);
  ASSERT_EQ(ms.size(), 16u);
  for (size_t k = 0; k < ms.size(); ++k) {
    EXPECT_EQ(ms[k].index, static_cast<int64_t>(k));
    EXPECT_EQ(ms[k].matchup == 0, k < 6) << k;  // the first phase: matchup 0 alone
    EXPECT_EQ(ms[k].seed, MatchSeed(b.seed, static_cast<int64_t>(k)));
  }
  // The second phase on its own is balanced like a batch of its own.
  BatchSpec second = b;
  second.matchups.erase(second.matchups.begin());
  for (auto& m : second.matchups) {
    m.after_training = false;
  }
  std::vector<MatchSpec> alone = ExpandBatch(second);
  for (size_t k = 0; k < alone.size(); ++k) {
    EXPECT_EQ(ms[6 + k].matchup, alone[k].matchup + 1);
    EXPECT_EQ(ms[6 + k].swapped, alone[k].swapped);
  }
}

TEST(MatchSpecTest, SeedsAreDeterministicDistinctAndFitAnInt) {
  BatchSpec b = MakeBatch({{100, true}});
  std::vector<MatchSpec> a = ExpandBatch(b);
  std::vector<MatchSpec> again = ExpandBatch(b);
  EXPECT_EQ(a, again);
  std::set<uint64_t> seeds;
  for (const auto& m : a) {
    EXPECT_LT(m.seed, 2147483647u);
    seeds.insert(m.seed);
  }
  EXPECT_EQ(seeds.size(), a.size());
  b.seed = 100;
  EXPECT_NE(ExpandBatch(b)[0].seed, a[0].seed);
}

// The order the expansion had when it scanned every matchup for every match
// (O(matches x matchups)): the faster one must give exactly it, since match
// indices and seeds follow from it.
std::vector<std::pair<int64_t, bool>> ReferenceOrder(const BatchSpec& spec) {
  std::vector<std::pair<int64_t, bool>> out;  // matchup, swapped
  for (bool after : {false, true}) {
    const size_t n = spec.matchups.size();
    int64_t total = 0;
    for (const auto& m : spec.matchups) {
      total += m.after_training == after ? m.MatchCount() : 0;
    }
    std::vector<int64_t> emitted(n, 0);
    for (int64_t k = 0; k < total; ++k) {
      size_t best = n;
      int64_t best_deficit = 0;
      for (size_t m = 0; m < n; ++m) {
        const int64_t count = spec.matchups[m].MatchCount();
        if (spec.matchups[m].after_training != after || emitted[m] == count) {
          continue;
        }
        const int64_t deficit = (k + 1) * count - emitted[m] * total;
        if (best == n || deficit > best_deficit) {
          best = m;
          best_deficit = deficit;
        }
      }
      out.emplace_back(static_cast<int64_t>(best),
                       spec.matchups[best].swap_sides && emitted[best] % 2 == 1);
      ++emitted[best];
    }
  }
  return out;
}

TEST(MatchSpecTest, ExpansionKeepsTheOrderOfTheScanOverEveryMatchup) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::pair<int64_t, bool>> shape;
    const int n = 1 + static_cast<int>(rng() % 12);
    for (int i = 0; i < n; ++i) {
      shape.emplace_back(static_cast<int64_t>(rng() % 6), rng() % 2 == 0);  // 0-5 rounds
    }
    BatchSpec b = MakeBatch(shape);
    for (auto& m : b.matchups) {
      m.after_training = rng() % 4 == 0;
    }
    const std::vector<MatchSpec> got = ExpandBatch(b);
    const auto want = ReferenceOrder(b);
    ASSERT_EQ(got.size(), want.size()) << "trial " << trial;
    for (size_t k = 0; k < got.size(); ++k) {
      ASSERT_EQ(got[k].matchup, want[k].first) << "trial " << trial << ", match " << k;
      ASSERT_EQ(got[k].swapped, want[k].second) << "trial " << trial << ", match " << k;
      ASSERT_EQ(got[k].index, static_cast<int64_t>(k));
    }
  }
}

TEST(MatchSpecTest, JsonRoundTrip) {
  MatchSpec m{5, 1, 2, true, "Cyrus2018", "Oxsy2017", 12345};
  Result<MatchSpec> back = MatchSpec::FromJson(m.ToJson());
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(*back, m);
  EXPECT_FALSE(MatchSpec::FromJson(nlohmann::json::parse(R"({"index": 1})")).ok());
}

}  // namespace
}  // namespace kickoff
