#include "core/sequential_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <utility>

#include "core/batch_spec.h"
#include "core/strict_json.h"
#include "tests/support/temp_dir.h"

namespace kickoff {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

json HeadToHead() {
  return json::parse(R"({
    "name": "h2h",
    "matchups": [{"left": "Cyrus2018", "right": "Cyrus2017", "rounds": 100, "swap_sides": true},
                 {"left": "Cyrus2018", "right": "Helios2017", "rounds": 3}],
    "sequential": {"test": "head_to_head", "candidate": "Cyrus2018", "baseline": "Cyrus2017",
                   "elo0": 0, "elo1": 50}
  })");
}

json CommonOpponents() {
  return json::parse(R"({
    "name": "t3",
    "matchups": [{"left": "Cyrus2017", "right": "Helios2017", "rounds": 25, "swap_sides": true},
                 {"left": "Cyrus2017", "right": "Gliders2016", "rounds": 10, "swap_sides": true},
                 {"left": "Cyrus2018", "right": "Helios2017", "rounds": 25, "swap_sides": true},
                 {"left": "Gliders2016", "right": "Cyrus2018", "rounds": 10, "swap_sides": true},
                 {"left": "Cyrus2017", "right": "Cyrus2018", "rounds": 5}],
    "sequential": {"test": "common_opponents", "candidate": "Cyrus2018",
                   "baseline": "Cyrus2017", "goals0": 0, "goals1": 0.5, "alpha": 0.05,
                   "beta": 0.1}
  })");
}

// The parse's error message, or "" when the batch parses.
std::string Error(const json& doc) {
  Result<BatchSpec> spec = ParseBatchSpec(doc, "x.json");
  return spec.ok() ? "" : spec.status().message();
}

SequentialLayout Layout(const json& doc) {
  Result<BatchSpec> spec = ParseBatchSpec(doc, "x.json");
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  Diagnostics diag("x.json");
  SequentialLayout layout = LayoutSequential(*spec, diag);
  EXPECT_TRUE(diag.empty());
  return layout;
}

TEST(SequentialSpecTest, HeadToHeadReadsWithDefaults) {
  Result<BatchSpec> spec = ParseBatchSpec(HeadToHead(), "x.json");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  ASSERT_TRUE(spec->sequential.has_value());
  const SequentialSpec& s = *spec->sequential;
  EXPECT_EQ(s.test, SequentialTest::kHeadToHead);
  EXPECT_EQ(s.candidate, "Cyrus2018");
  EXPECT_EQ(s.baseline, "Cyrus2017");
  EXPECT_EQ(s.elo1, 50);
  EXPECT_EQ(s.elo_model, EloModel::kLogistic);
  EXPECT_EQ(s.alpha, 0.05);
  EXPECT_EQ(s.beta, 0.05);

  const SequentialLayout layout = Layout(HeadToHead());
  ASSERT_EQ(layout.parts.size(), 1u);
  EXPECT_EQ(layout.parts[0].candidate, 0);
  EXPECT_TRUE(layout.pairs);
  EXPECT_EQ(layout.units, 100);
  EXPECT_EQ(layout.matches, 200);
  EXPECT_EQ(layout.matches_per_unit, 2);
  EXPECT_EQ(layout.PartOf(0), 0);
  EXPECT_EQ(layout.PartOf(1), -1);  // against Helios2017: not in the test
}

TEST(SequentialSpecTest, CommonOpponentsPairTheMatchupsOfEachOpponent) {
  const SequentialLayout layout = Layout(CommonOpponents());
  ASSERT_EQ(layout.parts.size(), 2u);
  // By opponent name: Gliders2016, then Helios2017.
  EXPECT_EQ(layout.parts[0].opponent, "Gliders2016");
  EXPECT_EQ(layout.parts[0].candidate, 3);
  EXPECT_EQ(layout.parts[0].baseline, 1);
  EXPECT_EQ(layout.parts[1].opponent, "Helios2017");
  EXPECT_EQ(layout.parts[1].candidate, 2);
  EXPECT_EQ(layout.parts[1].baseline, 0);
  EXPECT_EQ(layout.units, 35);
  EXPECT_EQ(layout.matches, 140);  // the head-to-head matchup is not in it
  EXPECT_EQ(layout.matches_per_unit, 4);
  EXPECT_EQ(layout.PartOf(4), -1);
}

TEST(SequentialSpecTest, BothEloModelsTakeTheWholeRange) {
  // The normalised model represents every bound within the limit (the
  // header says why), so [0, 300] to [-2000, 2000] are valid specs, and the
  // statistics handle them (tests/unit/analysis/sprt_bounds_test.cc).
  for (const char* model : {"logistic", "normalized"}) {
    for (auto [elo0, elo1] : {std::pair{0, 300}, {0, 400}, {0, 1000}, {0, 2000}, {-2000, 2000}}) {
      json doc = HeadToHead();
      doc["sequential"]["elo_model"] = model;
      doc["sequential"]["elo0"] = elo0;
      doc["sequential"]["elo1"] = elo1;
      EXPECT_EQ(Error(doc), "") << model << " " << elo0 << " " << elo1;
    }
  }
  json doc = HeadToHead();
  doc["sequential"]["elo_model"] = "normalized";
  doc["sequential"]["elo1"] = kMaxSequentialElo + 1;
  EXPECT_EQ(Error(doc), "x.json: /sequential/elo1: must be between -2000 and 2000");
}

TEST(SequentialSpecTest, ToJsonRoundTrips) {
  for (const json& doc : {HeadToHead(), CommonOpponents()}) {
    Result<BatchSpec> spec = ParseBatchSpec(doc, "x.json");
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    Result<BatchSpec> again = ParseBatchSpec(spec->ToJson(), "again");
    ASSERT_TRUE(again.ok()) << again.status().message();
    EXPECT_EQ(again->ToJson(), spec->ToJson());
    EXPECT_EQ(again->sequential->ToJson(), spec->sequential->ToJson());
  }
}

// The shipped real study: the test covers phase 2 only, where cyrus2017-real
// plays helios-base and Cyrus2DBase a second time.
TEST(SequentialSpecTest, TheRealExperimentsTestCoversThePhaseAfterTraining) {
  auto doc = ReadStrictJsonFile(
      kickoff::testing::SourcePath("configs/matchups/real-experiment-2018.json"));
  ASSERT_TRUE(doc.ok()) << doc.status().message();
  Result<BatchSpec> spec = ParseBatchSpec(*doc, "real-experiment-2018.json");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  Diagnostics diag("x");
  const SequentialLayout layout = LayoutSequential(*spec, diag);
  EXPECT_TRUE(diag.empty());
  ASSERT_EQ(layout.parts.size(), 2u);
  EXPECT_EQ(layout.parts[0].opponent, "Cyrus2DBase");
  EXPECT_EQ(layout.parts[0].candidate, 5);
  EXPECT_EQ(layout.parts[0].baseline, 4);
  EXPECT_EQ(layout.parts[1].opponent, "HeliosBase");
  EXPECT_EQ(layout.parts[1].candidate, 3);
  EXPECT_EQ(layout.parts[1].baseline, 2);
  EXPECT_EQ(layout.units, 100);
  EXPECT_EQ(layout.matches, 400);
  EXPECT_EQ(spec->sequential->ToJson()["after_training"], true);
  EXPECT_EQ(ParseBatchSpec(spec->ToJson(), "again")->ToJson(), spec->ToJson());
}

struct BadCase {
  const char* name;
  json (*base)();
  void (*edit)(json&);
  const char* message;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadSequentialTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadSequentialTest, NamesFileAndPointer) {
  json doc = GetParam().base();
  GetParam().edit(doc);
  EXPECT_THAT(Error(doc), HasSubstr(GetParam().message));
}

const BadCase kBadCases[] = {
    {"UnknownTest", HeadToHead, [](json& j) { j["sequential"]["test"] = "sprt"; },
     "x.json: /sequential/test: unknown test \"sprt\" (head_to_head or common_opponents)"},
    {"MissingBound", HeadToHead, [](json& j) { j["sequential"].erase("elo1"); },
     "x.json: /sequential: missing key \"elo1\""},
    {"BoundsInTheWrongOrder", HeadToHead, [](json& j) { j["sequential"]["elo1"] = -5; },
     "x.json: /sequential/elo1: must be above elo0 (H1 is the better case)"},
    {"BoundOutOfRange", HeadToHead, [](json& j) { j["sequential"]["elo1"] = 1e9; },
     "x.json: /sequential/elo1: must be between -2000 and 2000"},
    {"BoundAsString", HeadToHead, [](json& j) { j["sequential"]["elo0"] = "0"; },
     "x.json: /sequential/elo0: must be a number"},
    {"AlphaZero", HeadToHead, [](json& j) { j["sequential"]["alpha"] = 0; },
     "x.json: /sequential/alpha: must be a probability above 0 and below 0.5"},
    {"BetaTooLarge", HeadToHead, [](json& j) { j["sequential"]["beta"] = 0.7; },
     "x.json: /sequential/beta: must be a probability above 0 and below 0.5"},
    {"GoalBoundsInAHeadToHeadTest", HeadToHead, [](json& j) { j["sequential"]["goals1"] = 1; },
     "x.json: /sequential/goals1: unknown key"},
    {"UnknownEloModel", HeadToHead, [](json& j) { j["sequential"]["elo_model"] = "bayes"; },
     "x.json: /sequential/elo_model: unknown Elo model \"bayes\" (logistic or normalized)"},
    {"SameTeams", HeadToHead, [](json& j) { j["sequential"]["baseline"] = "Cyrus2018"; },
     "x.json: /sequential/baseline: must differ from the candidate"},
    {"CandidateDoesNotPlay", HeadToHead, [](json& j) { j["sequential"]["candidate"] = "Oxsy2017"; },
     "x.json: /sequential/candidate: team \"Oxsy2017\" plays in none of the matchups"},
    {"NoHeadToHeadMatchup", HeadToHead,
     [](json& j) {
       j["sequential"]["candidate"] = "Cyrus2017";
       j["sequential"]["baseline"] = "Helios2017";
     },
     "x.json: /sequential: no matchup plays Cyrus2017 against Helios2017"},
    {"MixedSwapSides", HeadToHead,
     [](json& j) {
       j["matchups"][1] = {{"left", "Cyrus2017"}, {"right", "Cyrus2018"}, {"rounds", 4}};
     },
     "x.json: /matchups/1: swap_sides differs from the test's first matchup"},
    {"AfterTraining", HeadToHead,
     [](json& j) {
       j["matchups"][0]["after_training"] = true;
       j["extract"] = {{"teams", {"Cyrus2017"}}, {"levels", {"low"}}};
       j["train"] = {{"teams", {"Cyrus2017"}}, {"levels", {"low"}}};
     },
     "x.json: /sequential: no matchup plays Cyrus2018 against Cyrus2017 before training "
     "(matchups after training are in the test only with \"after_training\": true)"},
    {"BeforeTrainingOnlyButTheTestIsAfter", HeadToHead,
     [](json& j) { j["sequential"]["after_training"] = true; },
     "x.json: /sequential: no matchup plays Cyrus2018 against Cyrus2017 after training (the test "
     "has \"after_training\": true)"},
    {"AfterTrainingNotABool", HeadToHead, [](json& j) { j["sequential"]["after_training"] = 1; },
     "x.json: /sequential/after_training: must be true or false, not integer"},
    {"OpponentOfOneSideOnly", CommonOpponents, [](json& j) { j["matchups"].erase(1); },
     "x.json: /sequential: opponent Gliders2016 must play the candidate in one matchup and the "
     "baseline in one (it plays them in 1 and 0)"},
    {"RoundsDiffer", CommonOpponents, [](json& j) { j["matchups"][0]["rounds"] = 24; },
     "x.json: /matchups/0: must have the rounds and swap_sides of /matchups/2 (the candidate's "
     "matchup against Helios2017)"},
    {"EloBoundsInACommonOpponentTest", CommonOpponents,
     [](json& j) { j["sequential"]["elo1"] = 5; }, "x.json: /sequential/elo1: unknown key"},
    {"GoalBoundsInTheWrongOrder", CommonOpponents, [](json& j) { j["sequential"]["goals1"] = 0; },
     "x.json: /sequential/goals1: must be above goals0 (H1 is the better case)"},
    {"NotAnObject", HeadToHead, [](json& j) { j["sequential"] = 3; },
     "x.json: /sequential: must be an object"},
};

INSTANTIATE_TEST_SUITE_P(All, BadSequentialTest, ::testing::ValuesIn(kBadCases),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace kickoff
