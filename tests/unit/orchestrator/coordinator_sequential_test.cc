// The coordinator's sequential tests on a real store: the decision after the
// unit that crosses a bound, the test's queued matches not needed, running
// ones kept, and the decision exactly once across restarts, also when
// kickoffd stopped between a completion and its decision.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/messages.h"
#include "core/sha256.h"
#include "core/strict_json.h"
#include "orchestrator/coordinator.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using kickoff::testing::SourcePath;
using nlohmann::json;

json Body(int64_t rounds) {
  json spec = {
      {"name", "sprt"},
      {"matchups",
       {{{"left", "Cyrus2018"}, {"right", "Cyrus2017"}, {"rounds", rounds}, {"swap_sides", true}},
        {{"left", "Cyrus2018"}, {"right", "Helios2017"}, {"rounds", 2}}}},
      {"sequential",
       {{"test", "head_to_head"},
        {"candidate", "Cyrus2018"},
        {"baseline", "Cyrus2017"},
        {"elo0", 0},
        {"elo1", 100}}}};
  return {{"spec", spec},
          {"teams", *ReadStrictJsonFile(SourcePath("configs/teams/minisim.json"))},
          {"server", *ReadStrictJsonFile(SourcePath("configs/servers/minisim.json"))}};
}

// The result of a leased match task in which the candidate won 2-0.
json CandidateWins(const json& task) {
  const bool left = task["payload"]["match"]["left"] == "Cyrus2018";
  return {{"outcome", "completed"}, {"left_score", left ? 2 : 0}, {"right_score", left ? 0 : 2}};
}

class CoordinatorSequentialTest : public ::testing::Test {
 protected:
  void SetUp() override { Reopen(); }

  void Reopen() {
    c_.reset();
    auto c = Coordinator::Open(dir_.File("data"), {});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    c_ = std::move(c).value();
  }

  json Lease(int64_t slots) {
    auto r = c_->Lease(json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", slots}}, now_);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return (*r)["tasks"];
  }

  void Complete(const json& task, const json& result, const json& artifacts = json::array()) {
    json body = {{"attempt_id", task["attempt_id"]},
                 {"success", true},
                 {"artifacts", artifacts},
                 {"result", result}};
    auto r = c_->Complete(task["id"].get<int64_t>(), body, ++now_);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
  }

  msg::BatchStatus Status(int64_t batch) {
    auto s = c_->ShowBatch(batch, now_);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    auto b = msg::BatchStatus::FromJson(*s, "status");
    EXPECT_TRUE(b.ok()) << b.status().ToString();
    return *b;
  }

  int64_t Submit(int64_t rounds) {
    auto s = c_->Submit(Body(rounds), now_);
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return (*s)["id"];
  }

  kickoff::testing::TempDir dir_;
  std::unique_ptr<Coordinator> c_;
  int64_t now_ = 1000;
};

TEST_F(CoordinatorSequentialTest, AClearWinnerStopsTheTestsQueuedMatches) {
  const int64_t batch = Submit(40);
  msg::BatchStatus b = Status(batch);
  ASSERT_TRUE(b.sequential.has_value());
  EXPECT_EQ(b.sequential->model, "pentanomial");
  EXPECT_EQ(b.sequential->units_planned, 40);
  EXPECT_EQ(b.sequential->matches_planned, 80);
  EXPECT_EQ(b.sequential->verdict, "");
  // Two matches at a time, the candidate winning each: the matches come in
  // balanced order, so the pairs complete as they go.
  json running;
  for (int i = 0; i < 100 && Status(batch).sequential->verdict.empty(); ++i) {
    running = Lease(2);
    ASSERT_FALSE(running.empty());
    for (const json& t : running) {
      Complete(t, CandidateWins(t));
    }
  }
  b = Status(batch);
  ASSERT_EQ(b.sequential->verdict, "H1");
  ASSERT_TRUE(b.sequential->decision_units.has_value());
  const int64_t units = *b.sequential->decision_units;
  EXPECT_GT(units, 0);
  EXPECT_LT(units, 40);
  EXPECT_EQ(b.sequential->decision_matches, 2 * units);
  EXPECT_GE(*b.sequential->decision_llr, b.sequential->upper);
  EXPECT_GT(b.matches.not_needed, 0);
  // What is left to play is outside the test (against Helios2017) or was
  // running at the decision; none of the test's queued matches is leased.
  for (const json& t : Lease(100)) {
    EXPECT_EQ(t["payload"]["match"]["right"], "Helios2017") << t.dump();
    Complete(t, CandidateWins(t));
  }
  // The results list the stopped matches, never played.
  auto results = c_->Results(batch);
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  auto rows = msg::BatchResults::FromJson(*results, "results");
  ASSERT_TRUE(rows.ok()) << rows.status().ToString();
  int64_t stopped = 0;
  for (const msg::MatchRow& m : rows->matches) {
    if (m.state == "not_needed") {
      ++stopped;
      EXPECT_FALSE(m.has_result());
    }
  }
  b = Status(batch);
  EXPECT_EQ(stopped, b.matches.not_needed);
  EXPECT_EQ(b.state, "finished");
  EXPECT_EQ(b.matches.done + b.matches.not_needed, b.matches.planned);
  EXPECT_EQ(b.sequential->decision_units, units);

  // A restart keeps the decision as it was.
  Reopen();
  msg::BatchStatus again = Status(batch);
  EXPECT_EQ(again.sequential->verdict, "H1");
  EXPECT_EQ(again.sequential->decision_units, units);
  EXPECT_EQ(again.sequential->ToJson(), b.sequential->ToJson());
}

TEST_F(CoordinatorSequentialTest, HalfPairsDecideNothing) {
  const int64_t batch = Submit(20);
  // Only the matches with the candidate on the left complete; the others are
  // left leased. No pair is complete, so no unit counts.
  std::vector<json> open;
  for (const json& t : Lease(100)) {
    if (t["payload"]["match"]["left"] == "Cyrus2018" &&
        t["payload"]["match"]["right"] == "Cyrus2017") {
      Complete(t, CandidateWins(t));
    } else {
      open.push_back(t);
    }
  }
  msg::BatchStatus b = Status(batch);
  EXPECT_EQ(b.sequential->units, 0);
  EXPECT_EQ(b.sequential->verdict, "");
  EXPECT_EQ(b.matches.not_needed, 0);
}

TEST_F(CoordinatorSequentialTest, ADecisionLostInACrashIsTakenAtRestartOnce) {
  const int64_t batch = Submit(40);
  // Completions stored without the coordinator seeing them, as when kickoffd
  // stopped after committing them: the decision was never recorded.
  for (const json& t : Lease(40)) {
    const json r = CandidateWins(t);
    db::Completion c;
    c.task_id = t["id"];
    c.attempt_id = t["attempt_id"];
    c.now = ++now_;
    db::MatchResultRow row;
    row.left_team = t["payload"]["match"]["left"];
    row.right_team = t["payload"]["match"]["right"];
    row.left_score = r["left_score"].get<int64_t>();
    row.right_score = r["right_score"].get<int64_t>();
    c.match_result = row;
    ASSERT_TRUE(c_->store().Complete(c).ok());
  }
  ASSERT_FALSE(c_->store().GetSequentialDecision(batch)->has_value());
  Reopen();
  Result<std::optional<std::string>> stored = c_->store().GetSequentialDecision(batch);
  ASSERT_TRUE(stored.ok());
  ASSERT_TRUE(stored->has_value());
  msg::BatchStatus b = Status(batch);
  EXPECT_EQ(b.sequential->verdict, "H1");
  EXPECT_GT(b.matches.not_needed, 0);
  const std::string first = **stored;
  Reopen();
  EXPECT_EQ(**c_->store().GetSequentialDecision(batch), first);
  EXPECT_EQ(Status(batch).sequential->ToJson(), b.sequential->ToJson());
}

// A study's Table 3 under a test: phase 1 builds Helios2017's dataset, the
// test covers only the matchups after training (Cyrus2018 with the fresh
// model against Cyrus2017), decides there and stops what is left of them.
json StudyBody() {
  json spec = {{"name", "study"},
               {"matchups",
                {{{"left", "Cyrus2017"}, {"right", "Helios2017"}, {"rounds", 1}},
                 {{"left", "Cyrus2017"},
                  {"right", "Helios2017"},
                  {"rounds", 20},
                  {"swap_sides", true},
                  {"after_training", true}},
                 {{"left", "Cyrus2018"},
                  {"right", "Helios2017"},
                  {"rounds", 20},
                  {"swap_sides", true},
                  {"models", {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "low"}}}}}}}},
               {"extract", {{"teams", {"Helios2017"}}, {"levels", {"low"}}}},
               {"train", {{"teams", {"Helios2017"}}, {"levels", {"low"}}}},
               {"sequential",
                {{"test", "common_opponents"},
                 {"candidate", "Cyrus2018"},
                 {"baseline", "Cyrus2017"},
                 {"goals0", 0},
                 {"goals1", 0.5},
                 {"after_training", true}}}};
  return {{"spec", spec},
          {"teams", *ReadStrictJsonFile(SourcePath("configs/teams/minisim.json"))},
          {"server", *ReadStrictJsonFile(SourcePath("configs/servers/minisim.json"))}};
}

TEST_F(CoordinatorSequentialTest, ATestAfterTrainingCoversOnlyThatPhase) {
  auto s = c_->Submit(StudyBody(), now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const int64_t batch = (*s)["id"];
  msg::BatchStatus b = Status(batch);
  ASSERT_TRUE(b.sequential.has_value());
  EXPECT_EQ(b.sequential->units_planned, 20);
  EXPECT_EQ(b.sequential->matches_planned, 80);
  // Phase 1: one match, its extraction, the training. The dataset match is
  // outside the test whoever plays in it.
  json first = Lease(10);
  ASSERT_EQ(first.size(), 1u);
  Complete(first[0], {{"outcome", "completed"}, {"left_score", 0}, {"right_score", 4}});
  EXPECT_EQ(Status(batch).sequential->matches_counted, 0);
  EXPECT_EQ(Status(batch).sequential->matches_completed, 0);
  auto lease = [&](const char* kind) {
    auto r = c_->Lease(json{{"worker", "w"}, {"kinds", {kind}}, {"slots", 1}}, now_);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return (*r)["tasks"];
  };
  auto stage = [&](const json& task, const std::string& name) {
    auto slot = c_->staging().BeginUpload(task["id"].get<int64_t>(), task["attempt_id"], name, 5);
    ASSERT_TRUE(slot.ok()) << slot.status().ToString();
    std::ofstream(slot->path, std::ios::binary) << "bytes";
    auto d = Sha256File(slot->path);
    ASSERT_TRUE(d.ok());
    ASSERT_TRUE(c_->staging().FinishUpload(*slot, *d, d->size, d->sha256).ok());
  };
  json ex = lease("extract");
  ASSERT_EQ(ex.size(), 1u);
  const std::string shard =
      ex[0]["payload"]["log_id"].get<std::string>() + ".HELIOS2017.low.csv.gz";
  stage(ex[0], shard);
  Complete(ex[0],
           {{"shards",
             {{{"team", "Helios2017"}, {"level", "low"}, {"artifact", shard}, {"samples", 9}}}}},
           json::array({shard}));
  json train = lease("train");
  ASSERT_EQ(train.size(), 1u);
  stage(train[0], "Helios2017.low.model");
  Complete(train[0],
           {{"model",
             {{"artifact", "Helios2017.low.model"},
              {"samples", 9},
              {"metrics", {{"top1", 0.5}, {"top2", 0.75}}}}}},
           json::array({"Helios2017.low.model"}));
  // Phase 2: Cyrus2018 wins 3-0 or 2-0, Cyrus2017 draws; the test decides H1
  // after its tenth unit at the earliest and stops the rest.
  for (int i = 0; i < 100 && Status(batch).sequential->verdict.empty(); ++i) {
    json running = Lease(4);
    ASSERT_FALSE(running.empty());
    for (const json& t : running) {
      const json& m = t["payload"]["match"];
      const bool cand_left = m["left"] == "Cyrus2018";
      const bool cand = cand_left || m["right"] == "Cyrus2018";
      EXPECT_EQ(t["payload"]["models"].contains("Cyrus2018"), cand) << t.dump();
      const int64_t goals = cand ? 2 + t["id"].get<int64_t>() % 2 : 0;
      Complete(t, {{"outcome", "completed"},
                   {"left_score", cand_left ? goals : 0},
                   {"right_score", cand_left ? 0 : goals}});
    }
  }
  b = Status(batch);
  ASSERT_EQ(b.sequential->verdict, "H1");
  EXPECT_GE(*b.sequential->decision_units, 10);
  EXPECT_LT(*b.sequential->decision_units, 20);
  EXPECT_GT(b.matches.not_needed, 0);
  EXPECT_TRUE(Lease(100).empty());  // the rest of phase 2 was in the test
  b = Status(batch);
  EXPECT_EQ(b.state, "finished");
  EXPECT_EQ(b.sequential->matches_completed, b.matches.done - 1);  // all but the dataset match
}

}  // namespace
}  // namespace kickoff::orchestrator
