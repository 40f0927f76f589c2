#include "orchestrator/follow_ups.h"

#include <gtest/gtest.h>

#include "core/strict_json.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using kickoff::testing::SourcePath;
using nlohmann::json;

// Helios2017 against Gliders2016 and Oxsy2017 (one round each, both sides),
// Helios2017's passes extracted at two levels and trained on; then Cyrus2018
// plays Helios2017 twice with a model of Helios2017's low-level passes.
BatchPlan Plan(bool with_after_training = true) {
  json spec = *ReadStrictJsonFile(SourcePath("configs/matchups/dataset-helios2017.json"));
  spec["matchups"] = json::array({spec["matchups"][0], spec["matchups"][1]});
  spec["matchups"][0]["rounds"] = 1;
  spec["matchups"][1]["rounds"] = 1;
  spec["priority"] = 3;
  spec["limits"]["attempts"] = 2;
  spec["extract"]["levels"] = {"low", "high"};
  spec["train"]["levels"] = {"low", "high"};
  if (with_after_training) {
    spec["matchups"].push_back(
        {{"left", "Cyrus2018"},
         {"right", "Helios2017"},
         {"rounds", 2},
         {"models", {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "low"}}}}}});
  }
  Result<BatchSpec> s = ParseBatchSpec(spec, "spec");
  Result<TeamRegistry> teams = TeamRegistry::Parse(
      *ReadStrictJsonFile(SourcePath("configs/teams/minisim.json")), "teams", "/");
  Result<ServerSpec> server =
      ParseServerSpec(*ReadStrictJsonFile(SourcePath("configs/servers/minisim.json")), "server");
  EXPECT_TRUE(s.ok() && teams.ok() && server.ok());
  return {7, *s, *teams, *server};
}

template <typename Payload>
Payload Read(const db::NewTask& t) {
  Result<Payload> p = Payload::FromJson(json::parse(t.payload), "payload");
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return p.ok() ? *p : Payload{};
}

FinishedMatch Finished(const BatchPlan& plan, int64_t index, MatchOutcome outcome) {
  Result<std::vector<db::NewTask>> first = FirstPhaseTasks(plan);
  EXPECT_TRUE(first.ok());
  const db::NewTask& t = first->at(static_cast<size_t>(index));
  return {100 + index, t.seq, outcome, Read<msg::MatchPayload>(t)};
}

PhaseState State(int64_t matches, int64_t open_matches, int64_t extracts, int64_t open_extracts,
                 int64_t trains, int64_t open_trains) {
  return {{matches, open_matches}, {extracts, open_extracts}, {trains, open_trains}};
}

TEST(FollowUpsTest, TheFirstPhaseIsEveryMatchThatDoesNotWaitForTraining) {
  const BatchPlan plan = Plan();
  Result<std::vector<db::NewTask>> tasks = FirstPhaseTasks(plan);
  ASSERT_TRUE(tasks.ok()) << tasks.status().ToString();
  ASSERT_EQ(static_cast<int64_t>(tasks->size()), plan.spec.MatchesBeforeTraining());
  ASSERT_EQ(tasks->size(), 4u);
  for (size_t i = 0; i < tasks->size(); ++i) {
    const db::NewTask& t = tasks->at(i);
    EXPECT_EQ(t.kind, TaskKind::kMatch);
    EXPECT_EQ(t.seq, static_cast<int64_t>(i));
    EXPECT_EQ(t.priority, 3);
    EXPECT_EQ(t.max_attempts, 2);
    const msg::MatchPayload p = Read<msg::MatchPayload>(t);
    EXPECT_EQ(p.match.index, t.seq);
    EXPECT_EQ(p.left.name, p.match.left);
    EXPECT_EQ(p.right.name, p.match.right);
    EXPECT_FALSE(plan.spec.matchups[static_cast<size_t>(p.match.matchup)].after_training);
    EXPECT_TRUE(p.models.empty());
  }
}

TEST(FollowUpsTest, ACompletedMatchIsExtractedForTheTeamsOfTheExtractSectionThatPlayInIt) {
  const BatchPlan plan = Plan();
  const FinishedMatch m = Finished(plan, 1, MatchOutcome::kCompleted);
  std::optional<db::NewTask> t = ExtractTaskFor(plan, m);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->kind, TaskKind::kExtract);
  EXPECT_EQ(t->seq, 1);
  EXPECT_EQ(t->priority, 3);
  const msg::ExtractPayload p = Read<msg::ExtractPayload>(*t);
  EXPECT_EQ(p.match_task, 101);
  EXPECT_EQ(p.artifact, "game.rcg.gz");
  EXPECT_EQ(p.log_id, "b7-m00001-" + m.payload.match.left + "-vs-" + m.payload.match.right);
  EXPECT_EQ(p.teams, std::vector<std::string>{"Helios2017"});
  EXPECT_EQ(p.log_names.at("Helios2017"), "HELIOS2017");
  EXPECT_EQ(p.levels, (std::vector<FeatureLevel>{FeatureLevel::kLow, FeatureLevel::kHigh}));
}

TEST(FollowUpsTest, NothingIsExtractedFromAMatchThatDidNotCompleteOrHasNoTeamToExtract) {
  BatchPlan plan = Plan();
  EXPECT_FALSE(ExtractTaskFor(plan, Finished(plan, 0, MatchOutcome::kTimeout)).has_value());
  EXPECT_FALSE(ExtractTaskFor(plan, Finished(plan, 0, MatchOutcome::kInvalid)).has_value());
  plan.spec.extract->teams = {"Cyrus2017"};
  EXPECT_FALSE(ExtractTaskFor(plan, Finished(plan, 0, MatchOutcome::kCompleted)).has_value());
  plan.spec.extract.reset();
  EXPECT_FALSE(ExtractTaskFor(plan, Finished(plan, 0, MatchOutcome::kCompleted)).has_value());
}

TEST(FollowUpsTest, AMatchAfterTrainingIsNotExtracted) {
  const BatchPlan plan = Plan();
  FinishedMatch m = Finished(plan, 0, MatchOutcome::kCompleted);
  m.payload.match.matchup = 2;  // Cyrus2018 with its model, against Helios2017
  EXPECT_FALSE(ExtractTaskFor(plan, m).has_value());
  m.payload.match.matchup = 9;  // not a matchup of the batch
  EXPECT_FALSE(ExtractTaskFor(plan, m).has_value());
}

TEST(FollowUpsTest, TrainingStartsOnceNoMatchAndNoExtractionIsOpenAndOnlyOnce) {
  const BatchPlan plan = Plan();
  EXPECT_TRUE(TrainingTasks(plan, State(4, 1, 3, 0, 0, 0)).empty());
  EXPECT_TRUE(TrainingTasks(plan, State(4, 0, 4, 1, 0, 0)).empty());
  EXPECT_TRUE(TrainingTasks(plan, State(4, 0, 4, 0, 2, 2)).empty());
  const std::vector<db::NewTask> tasks = TrainingTasks(plan, State(4, 0, 3, 0, 0, 0));
  ASSERT_EQ(tasks.size(), 2u);  // one team, two levels
  for (size_t i = 0; i < tasks.size(); ++i) {
    EXPECT_EQ(tasks[i].kind, TaskKind::kTrain);
    EXPECT_EQ(tasks[i].seq, static_cast<int64_t>(i));
    const msg::TrainPayload p = Read<msg::TrainPayload>(tasks[i]);
    EXPECT_EQ(p.batch, 7);
    EXPECT_EQ(p.team, "Helios2017");
    EXPECT_EQ(p.level, i == 0 ? FeatureLevel::kLow : FeatureLevel::kHigh);
    EXPECT_EQ(p.hidden, (std::vector<int64_t>{256, 64}));
    EXPECT_EQ(p.epochs, 60);
  }
  BatchPlan no_train = Plan(false);
  no_train.spec.train.reset();
  EXPECT_TRUE(TrainingTasks(no_train, State(4, 0, 4, 0, 0, 0)).empty());
}

TEST(FollowUpsTest, EverySamplingExtractedIsTrainedAndAMatchUsesTheModelOfItsSampling) {
  BatchPlan plan = Plan();
  plan.spec.extract->sampling = {Sampling::kPass, Sampling::kPossession};
  plan.spec.matchups[2].models["Cyrus2018"].sampling = Sampling::kPossession;
  // The extract tasks write both.
  const FinishedMatch done = Finished(plan, 0, MatchOutcome::kCompleted);
  std::optional<db::NewTask> extract = ExtractTaskFor(plan, done);
  ASSERT_TRUE(extract.has_value());
  EXPECT_EQ(Read<msg::ExtractPayload>(*extract).sampling, plan.spec.extract->sampling);
  // A train task per team, sampling and level.
  const std::vector<db::NewTask> tasks = TrainingTasks(plan, State(4, 0, 4, 0, 0, 0));
  ASSERT_EQ(tasks.size(), 4u);
  const std::vector<std::pair<Sampling, FeatureLevel>> want = {
      {Sampling::kPass, FeatureLevel::kLow},
      {Sampling::kPass, FeatureLevel::kHigh},
      {Sampling::kPossession, FeatureLevel::kLow},
      {Sampling::kPossession, FeatureLevel::kHigh}};
  for (size_t i = 0; i < tasks.size(); ++i) {
    const msg::TrainPayload p = Read<msg::TrainPayload>(tasks[i]);
    EXPECT_EQ(std::pair(p.sampling, p.level), want[i]) << i;
    EXPECT_EQ(tasks[i].seq, static_cast<int64_t>(i));
  }
  // The matchup's model is the possession one, however new the pass one is.
  TrainedModel pass{30, "Helios2017", FeatureLevel::kLow, "pass.model"};
  TrainedModel held{29, "Helios2017", FeatureLevel::kLow, "held.model", Sampling::kPossession};
  Result<std::vector<db::NewTask>> after = AfterTrainingTasks(plan, {held, pass});
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  ASSERT_EQ(after->size(), 2u);
  const msg::ModelRef& model = Read<msg::MatchPayload>(after->at(0)).models.at("Cyrus2018");
  EXPECT_EQ(model.artifact, "held.model");
  EXPECT_EQ(model.sampling, Sampling::kPossession);
  // Without it, the matchup waits.
  after = AfterTrainingTasks(plan, {pass});
  ASSERT_TRUE(after.ok());
  EXPECT_TRUE(after->empty());
}

TEST(FollowUpsTest, MatchesAfterTrainingAreDueOnceTrainingHasEndedAndOnlyOnce) {
  const BatchPlan plan = Plan();
  EXPECT_FALSE(AfterTrainingIsDue(plan, State(4, 0, 4, 0, 0, 0)));  // not trained yet
  EXPECT_FALSE(AfterTrainingIsDue(plan, State(4, 0, 4, 0, 2, 1)));  // training
  EXPECT_TRUE(AfterTrainingIsDue(plan, State(4, 0, 4, 0, 2, 0)));
  EXPECT_FALSE(AfterTrainingIsDue(plan, State(6, 2, 4, 0, 2, 0)));         // queued already
  EXPECT_FALSE(AfterTrainingIsDue(Plan(false), State(4, 0, 4, 0, 2, 0)));  // none to play
}

TEST(FollowUpsTest, MatchesAfterTrainingPlayWithTheNewestModelOfTheirUse) {
  const BatchPlan plan = Plan();
  Result<std::vector<db::NewTask>> tasks =
      AfterTrainingTasks(plan, {{20, "Helios2017", FeatureLevel::kLow, "old.model"},
                                {21, "Helios2017", FeatureLevel::kHigh, "high.model"},
                                {22, "Helios2017", FeatureLevel::kLow, "new.model"}});
  ASSERT_TRUE(tasks.ok()) << tasks.status().ToString();
  ASSERT_EQ(tasks->size(), 2u);
  for (size_t i = 0; i < tasks->size(); ++i) {
    EXPECT_EQ(tasks->at(i).seq, plan.spec.MatchesBeforeTraining() + static_cast<int64_t>(i));
    const msg::MatchPayload p = Read<msg::MatchPayload>(tasks->at(i));
    EXPECT_EQ(p.match.matchup, 2);
    ASSERT_EQ(p.models.count("Cyrus2018"), 1u);
    const msg::ModelRef& model = p.models.at("Cyrus2018");
    EXPECT_EQ(model.task, 22);
    EXPECT_EQ(model.artifact, "new.model");
    EXPECT_EQ(model.team, "Helios2017");
    EXPECT_EQ(model.level, FeatureLevel::kLow);
  }
}

TEST(FollowUpsTest, AMatchupWhoseModelWasNotTrainedIsLeftOut) {
  const BatchPlan plan = Plan();
  Result<std::vector<db::NewTask>> tasks =
      AfterTrainingTasks(plan, {{21, "Helios2017", FeatureLevel::kHigh, "high.model"}});
  ASSERT_TRUE(tasks.ok()) << tasks.status().ToString();
  EXPECT_TRUE(tasks->empty());
}

TEST(FollowUpsTest, MatchesNotQueuedYetWaitForTrainingUntilTheBatchEnds) {
  const BatchPlan plan = Plan();  // 4 before training, 2 after
  PlannedMatches running = Planned(&plan, false, 4);
  EXPECT_EQ(running.planned, 6);
  EXPECT_EQ(running.waiting_for_training, 2);
  EXPECT_EQ(running.not_played, 0);
  PlannedMatches ended = Planned(&plan, true, 4);
  EXPECT_EQ(ended.planned, 6);
  EXPECT_EQ(ended.waiting_for_training, 0);
  EXPECT_EQ(ended.not_played, 2);
  EXPECT_EQ(Planned(&plan, true, 6).not_played, 0);
  PlannedMatches unread = Planned(nullptr, false, 3);
  EXPECT_EQ(unread.planned, 3);
  EXPECT_EQ(unread.waiting_for_training, 0);
}

}  // namespace
}  // namespace kickoff::orchestrator
