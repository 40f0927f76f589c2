// The coordinator's sequential tests on a real store: the decision after the
// unit that crosses a bound, the test's queued matches not needed, running
// ones kept, and the decision exactly once across restarts, also when
// kickoffd stopped between a completion and its decision.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/messages.h"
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

  void Complete(const json& task, const json& result) {
    json body = {{"attempt_id", task["attempt_id"]},
                 {"success", true},
                 {"artifacts", json::array()},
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

}  // namespace
}  // namespace kickoff::orchestrator
