#include "core/task_payloads.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

namespace kickoff::msg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

TeamSpec Team(const std::string& name, const std::string& team_name) {
  TeamSpec t;
  t.name = name;
  t.team_name = team_name;
  t.argv = {"/opt/teams/" + name + "/start.sh", "-p", "{port}"};
  t.working_dir = "/opt/teams/" + name;
  t.detaches = true;
  t.env = {{"LD_LIBRARY_PATH", "/opt/rcss/lib"}};
  return t;
}

MatchPayload GoodMatch() {
  MatchPayload p;
  p.match.index = 3;
  p.match.matchup = 1;
  p.match.left = "Cyrus2018";
  p.match.right = "Helios2017";
  p.match.seed = 99;
  p.left = Team("Cyrus2018", "CYRUS");
  p.right = Team("Helios2017", "HELIOS");
  p.server.name = "rcssserver19";
  p.server.binary = "/opt/rcss/bin/rcssserver";
  p.server.options = {{"server::synch_mode", true}};
  p.batch_options = {{"server::half_time", 300}};
  p.limits.attempts = 2;
  p.limits.stall_seconds = 30;
  p.models["Cyrus2018"] = {12, "Cyrus2018.high.model", "Cyrus2018", FeatureLevel::kHigh};
  return p;
}

TEST(TaskPayloadsTest, AMatchPayloadReadsBackAsItWasWritten) {
  const MatchPayload p = GoodMatch();
  Result<MatchPayload> back = MatchPayload::FromJson(p.ToJson(), "payload");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->match, p.match);
  EXPECT_EQ(back->left.ToJson(), p.left.ToJson());
  EXPECT_EQ(back->right.ToJson(), p.right.ToJson());
  EXPECT_EQ(back->server.ToJson(), p.server.ToJson());
  EXPECT_EQ(back->batch_options, p.batch_options);
  EXPECT_EQ(back->limits.attempts, 2);
  EXPECT_EQ(back->limits.stall_seconds, 30);
  ASSERT_EQ(back->models.count("Cyrus2018"), 1u);
  EXPECT_EQ(back->models.at("Cyrus2018").task, 12);
  EXPECT_EQ(back->models.at("Cyrus2018").artifact, "Cyrus2018.high.model");
  EXPECT_EQ(back->ToJson(), p.ToJson());
}

// What a worker is sent is read like any input: each problem with its pointer.
TEST(TaskPayloadsTest, AMatchPayloadThatDoesNotFitSaysWhere) {
  struct Case {
    std::function<void(json&)> spoil;
    std::string error;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j.erase("server"); }, "missing key \"server\""},
      {[](json& j) { j["left"]["argv"] = json::array(); },
       "payload: /left/argv: must start with the program"},
      {[](json& j) { j["right"]["name"] = "Oxsy2017"; }, "are not the match's"},
      {[](json& j) { j["match"]["seed"] = "x"; }, "payload: /match/seed:"},
      {[](json& j) { j["limits"]["attempts"] = 0; },
       "payload: /limits/attempts: must be a positive integer"},
      {[](json& j) { j["models"]["Cyrus2018"]["artifact"] = "../../etc/passwd"; },
       "payload: /models/Cyrus2018/artifact: \"../../etc/passwd\" is not a safe file name"},
      {[](json& j) { j["models"]["Oxsy2017"] = j["models"]["Cyrus2018"]; },
       "payload: /models/Oxsy2017: team Oxsy2017 does not play in this match"},
      {[](json& j) { j["models"]["Cyrus2018"]["level"] = "ultra"; },
       "payload: /models/Cyrus2018/level: unknown level \"ultra\""},
      {[](json& j) { j["extra"] = 1; }, "payload: /extra: unknown key"},
      {[](json& j) { j = json::array(); }, "must be an object"},
  };
  for (const Case& c : cases) {
    json j = GoodMatch().ToJson();
    c.spoil(j);
    Result<MatchPayload> p = MatchPayload::FromJson(j, "payload");
    ASSERT_FALSE(p.ok()) << j.dump();
    EXPECT_THAT(p.status().message(), HasSubstr(c.error)) << j.dump();
  }
}

TEST(TaskPayloadsTest, AnExtractPayloadReadsBackAndRefusesWhatDoesNotFit) {
  ExtractPayload p;
  p.match_task = 5;
  p.artifact = "game.rcg.gz";
  p.log_id = "b1-m00004-Cyrus2018-vs-Helios2017";
  p.left = "Cyrus2018";
  p.right = "Helios2017";
  p.teams = {"Helios2017"};
  p.log_names = {{"Helios2017", "HELIOS"}};
  p.levels = {FeatureLevel::kLow, FeatureLevel::kHigh};
  Result<ExtractPayload> back = ExtractPayload::FromJson(p.ToJson(), "payload");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->ToJson(), p.ToJson());
  EXPECT_EQ(back->log_names.at("Helios2017"), "HELIOS");

  json no_name = p.ToJson();
  no_name["log_teams"] = json::object();
  EXPECT_THAT(ExtractPayload::FromJson(no_name, "payload").status().message(),
              HasSubstr("payload: /log_teams: missing key \"Helios2017\""));
  json bad_level = p.ToJson();
  bad_level["levels"][1] = "top";
  EXPECT_THAT(ExtractPayload::FromJson(bad_level, "payload").status().message(),
              HasSubstr("payload: /levels/1: unknown level \"top\""));
  json bad_id = p.ToJson();
  bad_id["log_id"] = "a/b";
  EXPECT_THAT(ExtractPayload::FromJson(bad_id, "payload").status().message(),
              HasSubstr("payload: /log_id: \"a/b\" is not a safe file name"));

  // The samplings: pass when a payload stored before them has none.
  p.sampling = {Sampling::kPossession, Sampling::kPass};
  back = ExtractPayload::FromJson(p.ToJson(), "payload");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->sampling, p.sampling);
  json before = p.ToJson();
  before.erase("sampling");
  back = ExtractPayload::FromJson(before, "payload");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->sampling, std::vector<Sampling>{Sampling::kPass});
  json twice = p.ToJson();
  twice["sampling"] = {"pass", "pass"};
  EXPECT_THAT(ExtractPayload::FromJson(twice, "payload").status().message(),
              HasSubstr("payload: /sampling/1: sampling \"pass\" is listed twice"));
  json unknown = p.ToJson();
  unknown["sampling"] = {"all"};
  EXPECT_THAT(ExtractPayload::FromJson(unknown, "payload").status().message(),
              HasSubstr("payload: /sampling/0: unknown sampling \"all\""));
  json none = p.ToJson();
  none["sampling"] = json::array();
  EXPECT_THAT(ExtractPayload::FromJson(none, "payload").status().message(),
              HasSubstr("payload: /sampling: must list at least one sampling"));
}

TEST(TaskPayloadsTest, ATrainPayloadReadsBackAndRefusesWhatDoesNotFit) {
  TrainPayload p;
  p.batch = 4;
  p.team = "Cyrus2018";
  p.level = FeatureLevel::kMid;
  p.hidden = {128};
  p.epochs = 7;
  p.seed = 3;
  p.max_samples = 900;
  Result<TrainPayload> back = TrainPayload::FromJson(p.ToJson(), "payload");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->ToJson(), p.ToJson());

  json wide = p.ToJson();
  wide["hidden"] = json::array({64, 5000});
  EXPECT_THAT(TrainPayload::FromJson(wide, "payload").status().message(),
              HasSubstr("payload: /hidden/1: must be a layer width from 1 to 4096"));
  json long_run = p.ToJson();
  long_run["epochs"] = kMaxEpochs + 1;
  EXPECT_THAT(TrainPayload::FromJson(long_run, "payload").status().message(),
              HasSubstr("payload: /epochs: must be at most"));
  json no_level = p.ToJson();
  no_level.erase("level");
  EXPECT_THAT(TrainPayload::FromJson(no_level, "payload").status().message(),
              HasSubstr("missing key \"level\""));

  p.sampling = Sampling::kPossession;
  back = TrainPayload::FromJson(p.ToJson(), "payload");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->sampling, Sampling::kPossession);
  json before = p.ToJson();
  before.erase("sampling");  // stored before samplings: pass
  EXPECT_EQ(TrainPayload::FromJson(before, "payload")->sampling, Sampling::kPass);
  json bad = p.ToJson();
  bad["sampling"] = "held";
  EXPECT_THAT(TrainPayload::FromJson(bad, "payload").status().message(),
              HasSubstr("payload: /sampling: unknown sampling \"held\" (known: pass, possession)"));
}

}  // namespace
}  // namespace kickoff::msg
