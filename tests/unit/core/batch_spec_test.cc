#include "core/batch_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/strict_json.h"
#include "core/team_spec.h"
#include "tests/support/temp_dir.h"

namespace kickoff {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

constexpr const char* kRegistry = R"({
  "teams": [
    {"name": "Helios2017", "team_name": "HELIOS2017", "argv": ["minisim-team", "-p", "{port}"]},
    {"name": "Gliders2016", "team_name": "Gliders2016", "argv": ["minisim-team", "-p", "{port}"]},
    {"name": "Cyrus2017", "team_name": "CYRUS", "argv": ["minisim-team", "-p", "{port}"]},
    {"name": "Cyrus2018", "team_name": "CYRUS", "argv": ["minisim-team", "-p", "{port}"]}
  ]
})";

json BaseBatch() {
  return json::parse(R"({
    "name": "t3",
    "matchups": [
      {"left": "Cyrus2017", "right": "Helios2017", "rounds": 2, "swap_sides": true},
      {"left": "Cyrus2018", "right": "Gliders2016", "rounds": 3}
    ],
    "extract": {"teams": ["Helios2017"], "levels": ["low", "high"]},
    "train": {"teams": ["Helios2017"], "levels": ["low"]},
    "report": {"kind": "table3", "baseline": "Cyrus2017", "candidate": "Cyrus2018"}
  })");
}

// Parses text (a whole batch file) and, when it parses, validates it against
// kRegistry; returns the error message or "" when all is well.
std::string Check(const std::string& text) {
  Result<json> doc = ParseStrictJson(text, "x.json");
  if (!doc.ok()) {
    return doc.status().message();
  }
  Result<BatchSpec> spec = ParseBatchSpec(*doc, "x.json");
  if (!spec.ok()) {
    return spec.status().message();
  }
  Result<TeamRegistry> reg = TeamRegistry::Parse(json::parse(kRegistry), "teams.json", "/");
  EXPECT_TRUE(reg.ok()) << reg.status().ToString();
  Status v = ValidateBatch(*spec, "x.json", *reg);
  return v.ok() ? "" : v.message();
}

std::string CheckEdited(void (*edit)(json&)) {
  json doc = BaseBatch();
  edit(doc);
  return Check(doc.dump(2));
}

TEST(BatchSpecTest, BaseBatchIsValid) {
  EXPECT_EQ(Check(BaseBatch().dump()), "");
  Result<BatchSpec> spec = ParseBatchSpec(BaseBatch(), "x.json");
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->MatchCount(), 2 * 2 + 3);
  EXPECT_EQ(spec->limits.attempts, 3);
  EXPECT_EQ(spec->train->hidden, (std::vector<int64_t>{256, 64}));
  EXPECT_EQ(spec->train->max_samples, 50000);
}

TEST(BatchSpecTest, SamplingIsPassUnlessSaid) {
  Result<BatchSpec> spec = ParseBatchSpec(BaseBatch(), "x.json");
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->extract->sampling, std::vector<Sampling>{Sampling::kPass});
  EXPECT_FALSE(spec->ToJson()["extract"].contains("sampling"));  // files as they were
  json j = BaseBatch();
  j["extract"]["sampling"] = "possession";
  spec = ParseBatchSpec(j, "x.json");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  EXPECT_EQ(spec->extract->sampling, std::vector<Sampling>{Sampling::kPossession});
  j["extract"]["sampling"] = {"possession", "pass"};
  j["matchups"][1]["models"] = {
      {"Cyrus2018", {{"team", "Helios2017"}, {"level", "low"}, {"sampling", "possession"}}}};
  spec = ParseBatchSpec(j, "x.json");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  EXPECT_EQ(spec->extract->sampling,
            (std::vector<Sampling>{Sampling::kPossession, Sampling::kPass}));
  EXPECT_EQ(spec->matchups[1].models.at("Cyrus2018").sampling, Sampling::kPossession);
  Result<BatchSpec> again = ParseBatchSpec(spec->ToJson(), "again");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->ToJson(), spec->ToJson());
  EXPECT_EQ(again->matchups[1].models.at("Cyrus2018").sampling, Sampling::kPossession);
}

TEST(BatchSpecTest, ToJsonRoundTrips) {
  Result<BatchSpec> spec = ParseBatchSpec(BaseBatch(), "x.json");
  ASSERT_TRUE(spec.ok());
  Result<BatchSpec> again = ParseBatchSpec(spec->ToJson(), "again");
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(again->ToJson(), spec->ToJson());
}

struct BadCase {
  const char* name;
  void (*edit)(json&);
  const char* message;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadBatchTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadBatchTest, NamesFileAndPointer) {
  std::string msg = CheckEdited(GetParam().edit);
  EXPECT_THAT(msg, HasSubstr(GetParam().message));
}

const BadCase kBadCases[] = {
    {"UnknownTopLevelKey", [](json& j) { j["colour"] = "red"; }, "x.json: /colour: unknown key"},
    {"MissingName", [](json& j) { j.erase("name"); }, "x.json: /: missing key \"name\""},
    {"ZeroRounds", [](json& j) { j["matchups"][1]["rounds"] = 0; },
     "x.json: /matchups/1/rounds: must be a positive integer"},
    {"NegativeRounds", [](json& j) { j["matchups"][0]["rounds"] = -3; },
     "x.json: /matchups/0/rounds: must be a positive integer"},
    {"RoundsAsString", [](json& j) { j["matchups"][0]["rounds"] = "2"; },
     "x.json: /matchups/0/rounds: must be a positive integer"},
    {"FractionalRounds", [](json& j) { j["matchups"][0]["rounds"] = 2.5; },
     "x.json: /matchups/0/rounds: must be a positive integer"},
    {"SwapSidesWrongType", [](json& j) { j["matchups"][0]["swap_sides"] = "yes"; },
     "x.json: /matchups/0/swap_sides: must be true or false, not string"},
    {"MisspelledMatchupKey", [](json& j) { j["matchups"][1]["swap_side"] = true; },
     "x.json: /matchups/1/swap_side: unknown key"},
    {"ModelForATeamNotInTheMatchup",
     [](json& j) {
       j["matchups"][1]["models"] = {{"Helios2017", {{"team", "Helios2017"}, {"level", "low"}}}};
     },
     "x.json: /matchups/1/models/Helios2017: team \"Helios2017\" does not play in this matchup"},
    {"ModelOfAnUntrainedTeam",
     [](json& j) {
       j["matchups"][1]["models"] = {{"Cyrus2018", {{"team", "Gliders2016"}, {"level", "low"}}}};
     },
     "x.json: /matchups/1/models/Cyrus2018/team: no model of \"Gliders2016\": it is not in "
     "/train/teams"},
    {"ModelOfAnUntrainedLevel",
     [](json& j) {
       j["matchups"][1]["models"] = {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "high"}}}};
     },
     "x.json: /matchups/1/models/Cyrus2018/level: level \"high\" is not in /train/levels"},
    {"ModelLevelUnknown",
     [](json& j) {
       j["matchups"][1]["models"] = {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "top"}}}};
     },
     "x.json: /matchups/1/models/Cyrus2018/level: must be one of low, mid, high"},
    {"ModelForATeamWithoutModelArgv",
     [](json& j) {
       j["matchups"][1]["models"] = {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "low"}}}};
     },
     "x.json: /matchups/1/models/Cyrus2018: team \"Cyrus2018\" takes no model: its registry entry "
     "in teams.json "
     "has no model_argv"},
    {"AfterTrainingWithoutTraining",
     [](json& j) {
       j.erase("train");
       j["matchups"][0]["after_training"] = true;
     },
     "x.json: /matchups/0: plays after training (models or after_training), but the batch has no "
     "\"train\" section"},
    {"SamePairingTwiceAfterTraining",
     [](json& j) {
       j["matchups"][0]["after_training"] = true;
       j["matchups"].push_back(j["matchups"][0]);
     },
     "x.json: /matchups/2: pairing Cyrus2017 vs Helios2017 appears twice after training"},
    {"NoMatchups", [](json& j) { j["matchups"] = json::array(); },
     "x.json: /matchups: must list at least one matchup"},
    {"MatchupsNotArray", [](json& j) { j["matchups"] = json::object(); },
     "x.json: /matchups: must be an array of matchups"},
    {"MatchupNotObject", [](json& j) { j["matchups"][1] = 7; },
     "x.json: /matchups/1: must be an object, not integer"},
    {"BadBatchName", [](json& j) { j["name"] = "my batch!"; },
     "x.json: /name: must be 1-64 characters of [A-Za-z0-9_.-]"},
    {"UnknownTeam", [](json& j) { j["matchups"][1]["right"] = "Oxsy2017"; },
     "x.json: /matchups/1/right: unknown team \"Oxsy2017\" (not in teams.json)"},
    {"DuplicatePairing",
     [](json& j) {
       j["matchups"][1] = {{"left", "Helios2017"}, {"right", "Cyrus2017"}, {"rounds", 1}};
     },
     "x.json: /matchups/1: pairing Helios2017 vs Cyrus2017 appears twice"},
    {"SameRcssNameOnBothSides",
     [](json& j) {
       j["matchups"][1] = {{"left", "Cyrus2017"}, {"right", "Cyrus2018"}, {"rounds", 1}};
     },
     "x.json: /matchups/1: both teams use the rcssserver name \"CYRUS\""},
    {"UnknownLevel", [](json& j) { j["extract"]["levels"][1] = "ultra"; },
     "x.json: /extract/levels/1: unknown level \"ultra\" (low, mid or high)"},
    {"UnknownSampling",
     [](json& j) {
       j["extract"]["sampling"] = {"pass", "every"};
     },
     "x.json: /extract/sampling/1: unknown sampling \"every\" (pass or possession)"},
    {"UnknownSamplingAsAString", [](json& j) { j["extract"]["sampling"] = "kicks"; },
     "x.json: /extract/sampling: unknown sampling \"kicks\" (pass or possession)"},
    {"SamplingTwice",
     [](json& j) {
       j["extract"]["sampling"] = {"possession", "possession"};
     },
     "x.json: /extract/sampling/1: sampling \"possession\" is listed twice"},
    {"NoSampling", [](json& j) { j["extract"]["sampling"] = json::array(); },
     "x.json: /extract/sampling: must be \"pass\", \"possession\" or a non-empty array"},
    {"SamplingNotAString", [](json& j) { j["extract"]["sampling"] = {1}; },
     "x.json: /extract/sampling/0: "},
    {"ModelOfASamplingNotExtracted",
     [](json& j) {
       j["matchups"][1]["models"] = {
           {"Cyrus2018", {{"team", "Helios2017"}, {"level", "low"}, {"sampling", "possession"}}}};
     },
     "x.json: /matchups/1/models/Cyrus2018/sampling: sampling \"possession\" is not in "
     "/extract/sampling"},
    {"ExtractTeamNotPlaying", [](json& j) { j["extract"]["teams"] = {"Oxsy2017"}; },
     "x.json: /extract/teams/0: team \"Oxsy2017\" plays in none of the matchups"},
    {"TrainWithoutExtract", [](json& j) { j.erase("extract"); },
     "x.json: /train: needs an \"extract\" section that produces its datasets"},
    {"TrainLevelNotExtracted", [](json& j) { j["train"]["levels"] = {"mid"}; },
     "x.json: /train/levels/0: level \"mid\" is not in /extract/levels"},
    {"HiddenLayerTooWide",
     [](json& j) {
       j["train"]["hidden"] = {256, 0};
     },
     "x.json: /train/hidden/1: must be an integer from 1 to 4096"},
    {"NoSamplesToTrainOn", [](json& j) { j["train"]["max_samples"] = 0; },
     "x.json: /train/max_samples: must be a positive integer"},
    {"Table3WithoutBaseline", [](json& j) { j["report"].erase("baseline"); },
     "x.json: /report: missing key \"baseline\""},
    {"ReportCandidateNotPlaying", [](json& j) { j["report"]["candidate"] = "Oxsy2017"; },
     "x.json: /report/candidate: team \"Oxsy2017\" plays in none of the matchups"},
    {"UnknownReportKind", [](json& j) { j["report"]["kind"] = "table4"; },
     "x.json: /report/kind: unknown report kind \"table4\" (table3, table2 or none)"},
    {"ReservedServerOption",
     [](json& j) {
       j["server"] = {{"options", {{"server::port", 6000}}}};
     },
     "x.json: /server/options/server::port: is set by the worker for every match (its port block)"},
    {"NonexistentRandomSeedOption",
     [](json& j) {
       j["server"] = {{"options", {{"server::random_seed", 1}}}};
     },
     "x.json: /server/options/server::random_seed: does not exist in rcssserver"},
    {"OptionValueNotScalar",
     [](json& j) {
       j["server"] = {{"options", {{"server::half_time", json::array()}}}};
     },
     "x.json: /server/options/server::half_time: must be a boolean, a number or a string"},
    {"OptionNameWithoutNamespace",
     [](json& j) {
       j["server"] = {{"options", {{"half_time", 30}}}};
     },
     "x.json: /server/options/half_time: option names look like \"server::name\""},
    {"NegativeSeed", [](json& j) { j["seed"] = -1; },
     "x.json: /seed: must be a non-negative integer"},
    {"ZeroAttempts",
     [](json& j) {
       j["limits"] = {{"attempts", 0}};
     },
     "x.json: /limits/attempts: must be a positive integer"},
    {"TooManyMatches", [](json& j) { j["matchups"][0]["rounds"] = 2000000; },
     "x.json: /matchups/0/rounds: must be at most 1000000"},
};

INSTANTIATE_TEST_SUITE_P(Cases, BadBatchTest, ::testing::ValuesIn(kBadCases),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(BatchSpecTest, APairingMayPlayBeforeAndAfterTraining) {
  json doc = BaseBatch();
  json later = doc["matchups"][0];
  later["after_training"] = true;
  doc["matchups"].push_back(later);
  doc["matchups"].push_back(
      {{"left", "Cyrus2018"},
       {"right", "Helios2017"},
       {"rounds", 1},
       {"models", {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "low"}}}}}});
  Result<BatchSpec> spec = ParseBatchSpec(doc, "x.json");
  ASSERT_TRUE(spec.ok()) << spec.status().ToString();
  EXPECT_TRUE(spec->matchups[2].after_training);
  EXPECT_TRUE(spec->matchups[3].after_training);  // implied by models
  EXPECT_EQ(spec->matchups[3].models.at("Cyrus2018").team, "Helios2017");
  EXPECT_EQ(spec->matchups[3].models.at("Cyrus2018").level, FeatureLevel::kLow);
  Result<BatchSpec> again = ParseBatchSpec(spec->ToJson(), "again");
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->ToJson(), spec->ToJson());
  EXPECT_EQ(again->matchups[3].models.at("Cyrus2018").team, "Helios2017");
}

TEST(BatchSpecTest, DuplicateJsonKeyIsAnError) {
  EXPECT_EQ(Check(R"({"name": "a", "matchups": [], "name": "b"})"), "x.json: /name: duplicate key");
  EXPECT_EQ(Check(R"({"name": "a", "matchups": [{"left": "A", "left": "B"}]})"),
            "x.json: /matchups/0/left: duplicate key");
}

TEST(BatchSpecTest, SyntaxErrorNamesLineAndColumn) {
  std::string msg = Check("{\n  \"name\": \"a\",\n  \"matchups\": [}\n");
  EXPECT_THAT(msg, HasSubstr("x.json: parse error at line 3, column 16"));
}

TEST(BatchSpecTest, ReportsEveryErrorAtOnce) {
  std::string msg = CheckEdited([](json& j) {
    j["matchups"][0]["rounds"] = 0;
    j["matchups"][1]["rounds"] = 0;
    j["bogus"] = 1;
  });
  EXPECT_THAT(msg, HasSubstr("/matchups/0/rounds"));
  EXPECT_THAT(msg, HasSubstr("/matchups/1/rounds"));
  EXPECT_THAT(msg, HasSubstr("/bogus: unknown key"));
}

TEST(BatchSpecTest, LoadNamesMissingFile) {
  Result<BatchSpec> r = LoadBatchSpec("/nonexistent/b.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_THAT(r.status().message(), HasSubstr("/nonexistent/b.json: cannot open file"));
}

// A null test: a team against itself under another name.
constexpr const char* kTwins = R"({
  "teams": [
    {"name": "A", "team_name": "A", "argv": ["minisim-team", "--style", "cyrus2017"]},
    {"name": "A.twin", "team_name": "A-B", "argv": ["minisim-team", "--style", "cyrus2017"]},
    {"name": "B", "team_name": "B", "argv": ["minisim-team", "--style", "helios2017"]},
    {"name": "A.env", "team_name": "A-E", "argv": ["minisim-team", "--style", "cyrus2017"],
     "env": {"X": "1"}, "synch_mode": false}
  ]
})";

json NullBatch(const std::string& left, const std::string& right) {
  return {{"name", "aa"},
          {"null_test", true},
          {"matchups", {{{"left", left}, {"right", right}, {"rounds", 2}, {"swap_sides", true}}}}};
}

std::string ValidateNull(const json& doc) {
  Result<BatchSpec> spec = ParseBatchSpec(doc, "aa.json");
  if (!spec.ok()) {
    return spec.status().message();
  }
  Result<TeamRegistry> reg = TeamRegistry::Parse(json::parse(kTwins), "twins.json", "/");
  EXPECT_TRUE(reg.ok()) << reg.status().ToString();
  Status v = ValidateBatch(*spec, "aa.json", *reg);
  return v.ok() ? "" : v.message();
}

TEST(BatchSpecNullTest, ATeamAgainstItsTwinInPairsIsANullTest) {
  EXPECT_EQ(ValidateNull(NullBatch("A", "A.twin")), "");
  Result<BatchSpec> spec = ParseBatchSpec(NullBatch("A", "A.twin"), "aa.json");
  ASSERT_TRUE(spec.ok());
  EXPECT_TRUE(spec->null_test);
  Result<BatchSpec> again = ParseBatchSpec(spec->ToJson(), "again");
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->null_test);
  EXPECT_FALSE(ParseBatchSpec(BaseBatch(), "x.json")->null_test);
  EXPECT_FALSE(ParseBatchSpec(BaseBatch(), "x.json")->ToJson().contains("null_test"));
}

TEST(BatchSpecNullTest, TwoProgramsAreRefusedNamingWhatDiffers) {
  EXPECT_EQ(ValidateNull(NullBatch("A", "B")),
            "aa.json: /matchups/0: a null test puts a team against itself, but \"A\" and \"B\" "
            "run different programs (their argv differ in twins.json)");
  EXPECT_THAT(ValidateNull(NullBatch("A", "A.env")),
              HasSubstr("/matchups/0: a null test puts a team against itself, but \"A\" and "
                        "\"A.env\" run different programs (their env, synch_mode differ"));
  // Without "null_test" the same matchup is an ordinary one.
  json plain = NullBatch("A", "B");
  plain.erase("null_test");
  EXPECT_EQ(ValidateNull(plain), "");
}

TEST(BatchSpecNullTest, ANullTestPlaysPairsWithoutModels) {
  json single = NullBatch("A", "A.twin");
  single["matchups"][0]["swap_sides"] = false;
  EXPECT_EQ(ValidateNull(single),
            "aa.json: /matchups/0/swap_sides: a null test plays pairs with the sides swapped: set "
            "\"swap_sides\": true");
  json model = NullBatch("A", "A.twin");
  model["matchups"][0]["models"] = {{"A", {{"team", "A"}}}};
  model["extract"] = {{"teams", {"A"}}, {"levels", {"high"}}};
  model["train"] = {{"teams", {"A"}}, {"levels", {"high"}}};
  EXPECT_THAT(ValidateNull(model), HasSubstr("aa.json: /matchups/0/models: a null test's teams "
                                             "play without models"));
  json bad = NullBatch("A", "A.twin");
  bad["null_test"] = "yes";
  EXPECT_THAT(ValidateNull(bad), HasSubstr("aa.json: /null_test: must be true or false"));
}

TEST(BatchSpecNullTest, TheShippedNullTestsAreNullTestsOfTheirRegistries) {
  const std::pair<const char*, const char*> shipped[] = {
      {"configs/matchups/aa-cyrus2017.json", "configs/teams/minisim.json"},
      {"configs/matchups/aa-helios2017.json", "configs/teams/minisim.json"},
      {"configs/matchups/aa-gliders2016.json", "configs/teams/minisim.json"},
      {"configs/matchups/aa-oxsy2017.json", "configs/teams/minisim.json"},
      {"configs/matchups/real-aa-helios-base.json", "configs/teams/rcss-prefix.json"},
      {"configs/matchups/real-aa-cyrus2dbase.json", "configs/teams/rcss-prefix.json"}};
  for (const auto& [batch, teams] : shipped) {
    Result<BatchSpec> spec = LoadBatchSpec(testing::SourcePath(batch));
    ASSERT_TRUE(spec.ok()) << spec.status().ToString();
    EXPECT_TRUE(spec->null_test) << batch;
    Result<TeamRegistry> reg = TeamRegistry::Load(testing::SourcePath(teams));
    ASSERT_TRUE(reg.ok()) << reg.status().ToString();
    EXPECT_TRUE(ValidateBatch(*spec, batch, *reg).ok()) << batch;
  }
}

}  // namespace
}  // namespace kickoff
