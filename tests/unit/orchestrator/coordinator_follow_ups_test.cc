// What follows a committed completion, on a real store through the route
// table: a failure there (injected with Coordinator::InjectFollowUpFault,
// an error or an exception) is answered 200 with the stored state, since
// the worker does not retry a refused completion and drops its shared
// artifacts (worker/delivery.cc), and is planned again, sequential decision
// included, at the next completion or lease check. And issue 37's batch: a
// normalised test on [0, 300] whose every completion answered 500.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/messages.h"
#include "core/strict_json.h"
#include "orchestrator/api_routes.h"
#include "orchestrator/coordinator.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using kickoff::testing::SourcePath;
using nlohmann::json;

json Config(const std::string& path) { return *ReadStrictJsonFile(SourcePath(path)); }

// 40 pairs of Cyrus2018 against Cyrus2017 under a head-to-head test.
json SequentialBody(const std::string& model, double elo1) {
  json spec = {
      {"name", "sprt"},
      {"matchups",
       {{{"left", "Cyrus2018"}, {"right", "Cyrus2017"}, {"rounds", 40}, {"swap_sides", true}}}},
      {"sequential",
       {{"test", "head_to_head"},
        {"candidate", "Cyrus2018"},
        {"baseline", "Cyrus2017"},
        {"elo0", 0},
        {"elo1", elo1},
        {"elo_model", model}}}};
  return {{"spec", spec},
          {"teams", Config("configs/teams/minisim.json")},
          {"server", Config("configs/servers/minisim.json")}};
}

// Two matches, each followed by an extract task.
json ExtractBody() {
  json spec = Config("configs/matchups/dataset-helios2017.json");
  spec["matchups"] = json::array({spec["matchups"][0]});
  spec["matchups"][0]["rounds"] = 1;
  spec.erase("train");
  spec.erase("report");
  return {{"spec", spec},
          {"teams", Config("configs/teams/minisim.json")},
          {"server", Config("configs/servers/minisim.json")}};
}

class CoordinatorFollowUpsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto c = Coordinator::Open(dir_.File("data"), {});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    c_ = std::move(c).value();
    router_ = std::make_unique<ApiRouter>(*c_);
  }

  ApiResponse Call(std::string_view method, const std::string& target, const json& body = json()) {
    return router_->Handle(method, target, body.is_null() ? "" : body.dump(), ++now_);
  }

  int64_t Submit(const json& body) {
    ApiResponse r = Call("POST", "/v1/batches", body);
    EXPECT_EQ(r.status, 201) << r.body.dump();
    return r.body["id"];
  }

  json Lease(const std::string& kind, int64_t slots) {
    ApiResponse r =
        Call("POST", "/v1/lease", {{"worker", "w"}, {"kinds", {kind}}, {"slots", slots}});
    EXPECT_EQ(r.status, 200) << r.body.dump();
    return r.body["tasks"];
  }

  // Completes a leased match with the candidate (or the left side) scoring
  // `own` and the other `other`; returns the HTTP answer.
  ApiResponse CompleteMatch(const json& task, int own, int other) {
    const bool left = task["payload"]["match"]["left"] != "Cyrus2017";
    const json result = {{"outcome", "completed"},
                         {"left_score", left ? own : other},
                         {"right_score", left ? other : own}};
    return Call("POST", "/v1/tasks/" + std::to_string(task["id"].get<int64_t>()) + "/complete",
                {{"attempt_id", task["attempt_id"]},
                 {"success", true},
                 {"artifacts", json::array()},
                 {"result", result}});
  }

  bool Decided(int64_t batch) {
    Result<std::optional<std::string>> d = c_->store().GetSequentialDecision(batch);
    EXPECT_TRUE(d.ok());
    return d.ok() && d->has_value();
  }

  int64_t NotNeeded(int64_t batch) {
    Result<std::vector<db::TaskRow>> tasks = c_->store().ListTasks(batch, TaskKind::kMatch);
    EXPECT_TRUE(tasks.ok());
    int64_t n = 0;
    for (const db::TaskRow& t : *tasks) {
      n += t.state == TaskState::kNotNeeded ? 1 : 0;
    }
    return n;
  }

  kickoff::testing::TempDir dir_;
  std::unique_ptr<Coordinator> c_;
  std::unique_ptr<ApiRouter> router_;
  int64_t now_ = 1000;
};

TEST_F(CoordinatorFollowUpsTest, AWideNormalizedTestAnswersEveryCompletionAndDecides) {
  // Issue 37: [0, 300] normalised on pairs threw out of the t-value
  // iteration after each pair's commit (500), and its status answered 500.
  const int64_t batch = Submit(SequentialBody("normalized", 300));
  for (int i = 0; i < 40 && !Decided(batch); ++i) {
    for (const json& t : Lease("match", 2)) {
      ApiResponse r = CompleteMatch(t, 1, 1);  // equal teams: draws
      ASSERT_EQ(r.status, 200) << r.body.dump();
      EXPECT_EQ(r.body["state"], "done");
    }
  }
  ASSERT_TRUE(Decided(batch));
  EXPECT_TRUE(c_->pending_follow_ups().empty());
  ApiResponse status = Call("GET", "/v1/batches/" + std::to_string(batch));
  ASSERT_EQ(status.status, 200) << status.body.dump();
  Result<msg::BatchStatus> b = msg::BatchStatus::FromJson(status.body, "status");
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->sequential->verdict, "H0");
  EXPECT_TRUE(std::isfinite(b->sequential->llr));
  EXPECT_GT(b->matches.not_needed, 0);
}

TEST_F(CoordinatorFollowUpsTest, AFailedDecisionAfterTheCommitIsAnswered200AndTakenAtTheNextTick) {
  const int64_t batch = Submit(SequentialBody("logistic", 100));
  int64_t calls = 0;
  c_->InjectFollowUpFault([&](int64_t) {
    ++calls;
    return Status::Internal("injected");
  });
  // 12 pairs, all won by the candidate: enough for H1 (the test decides on
  // fewer), but nothing is counted while planning fails.
  for (int i = 0; i < 12; ++i) {
    for (const json& t : Lease("match", 2)) {
      ApiResponse r = CompleteMatch(t, 2, 0);
      ASSERT_EQ(r.status, 200) << r.body.dump();  // stored: not a 500 the worker would act on
      EXPECT_EQ(r.body["state"], "done");
    }
  }
  EXPECT_GE(calls, 24);
  EXPECT_FALSE(Decided(batch));
  EXPECT_EQ(NotNeeded(batch), 0);
  EXPECT_THAT(c_->pending_follow_ups(), ::testing::ElementsAre(batch));
  // A lease check while it still fails keeps it pending.
  ASSERT_TRUE(c_->ReapExpired(++now_).ok());
  EXPECT_FALSE(Decided(batch));
  EXPECT_THAT(c_->pending_follow_ups(), ::testing::ElementsAre(batch));

  c_->InjectFollowUpFault(nullptr);
  ASSERT_TRUE(c_->ReapExpired(++now_).ok());  // the reaper's tick, no restart
  EXPECT_TRUE(c_->pending_follow_ups().empty());
  ASSERT_TRUE(Decided(batch));
  EXPECT_GT(NotNeeded(batch), 0);
  Result<json> shown = c_->ShowBatch(batch, ++now_);
  ASSERT_TRUE(shown.ok()) << shown.status().ToString();
  Result<msg::BatchStatus> b = msg::BatchStatus::FromJson(*shown, "status");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->sequential->verdict, "H1");
  EXPECT_LE(*b->sequential->decision_units, 12);
}

TEST_F(CoordinatorFollowUpsTest, AnExceptionAfterTheCommitIsPlannedAgainAtTheNextCompletion) {
  const int64_t batch = Submit(SequentialBody("logistic", 100));
  c_->InjectFollowUpFault([](int64_t) -> Status { throw std::runtime_error("injected throw"); });
  for (int i = 0; i < 12; ++i) {
    for (const json& t : Lease("match", 2)) {
      ASSERT_EQ(CompleteMatch(t, 2, 0).status, 200);
    }
  }
  EXPECT_FALSE(Decided(batch));
  c_->InjectFollowUpFault(nullptr);
  // The next completion (a match outside the units so far) plans the
  // pending batch first: the decision is taken on the 12 stored pairs.
  json next = Lease("match", 1);
  ASSERT_EQ(next.size(), 1u);
  ApiResponse r = CompleteMatch(next[0], 2, 0);
  ASSERT_EQ(r.status, 200) << r.body.dump();
  EXPECT_TRUE(c_->pending_follow_ups().empty());
  ASSERT_TRUE(Decided(batch));
  Result<std::optional<std::string>> d = c_->store().GetSequentialDecision(batch);
  Result<SequentialDecision> decision =
      SequentialDecision::FromJson(json::parse(**d), "stored decision");
  ASSERT_TRUE(decision.ok());
  EXPECT_EQ(decision->verdict, analysis::Verdict::kH1);
  EXPECT_LE(decision->units, 12);
}

TEST_F(CoordinatorFollowUpsTest, AMissedExtractTaskIsQueuedAtTheNextCompletion) {
  const int64_t batch = Submit(ExtractBody());
  json matches = Lease("match", 2);
  ASSERT_EQ(matches.size(), 2u);
  c_->InjectFollowUpFault([](int64_t) { return Status::Internal("injected"); });
  ASSERT_EQ(CompleteMatch(matches[0], 1, 0).status, 200);
  EXPECT_TRUE(Lease("extract", 10).empty());  // the follow-up failed
  EXPECT_THAT(c_->pending_follow_ups(), ::testing::ElementsAre(batch));
  c_->InjectFollowUpFault(nullptr);
  ASSERT_EQ(CompleteMatch(matches[1], 0, 0).status, 200);
  // Both matches' extract tasks: the one missed and the one just due.
  json extracts = Lease("extract", 10);
  ASSERT_EQ(extracts.size(), 2u);
  EXPECT_NE(extracts[0]["payload"]["match_task"], extracts[1]["payload"]["match_task"]);
  EXPECT_TRUE(c_->pending_follow_ups().empty());
}

TEST_F(CoordinatorFollowUpsTest, ARefusedCompletionIsStillRefused) {
  // Before the commit nothing changes: a stale attempt is 409, and nothing
  // is pending.
  Submit(SequentialBody("logistic", 100));
  json t = Lease("match", 1);
  ASSERT_EQ(t.size(), 1u);
  json stale = t[0];
  stale["attempt_id"] = "not-the-attempt";
  EXPECT_EQ(CompleteMatch(stale, 1, 0).status, 409);
  EXPECT_TRUE(c_->pending_follow_ups().empty());
}

}  // namespace
}  // namespace kickoff::orchestrator
