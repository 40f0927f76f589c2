#include "db/store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/temp_dir.h"

namespace kickoff::db {
namespace {

using ::testing::HasSubstr;

constexpr int64_t kLease = 30'000;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<std::unique_ptr<Store>> s = Store::Open(dir_.File("kickoff.db"));
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = std::move(s).value();
  }

  int64_t MakeBatch(int matches, int64_t max_attempts = 2, int64_t priority = 0) {
    NewBatch b;
    b.name = "b";
    b.label = "nightly-demo";
    b.spec = R"({"name": "b"})";
    for (int i = 0; i < matches; ++i) {
      b.tasks.push_back(
          {TaskKind::kMatch, i, priority, "{\"index\": " + std::to_string(i) + "}", max_attempts});
    }
    Result<int64_t> id = store_->CreateBatch(b, 1000);
    EXPECT_TRUE(id.ok()) << id.status().ToString();
    return *id;
  }

  std::vector<TaskRow> Lease(int64_t slots, int64_t now,
                             std::vector<TaskKind> kinds = {TaskKind::kMatch},
                             const std::string& worker = "w1") {
    Result<std::vector<TaskRow>> r = store_->LeaseTasks({worker, kinds, slots, now, kLease});
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return r.ok() ? *r : std::vector<TaskRow>{};
  }

  Completion Success(const TaskRow& t, int64_t now) {
    Completion c;
    c.task_id = t.id;
    c.attempt_id = *t.attempt_id;
    c.now = now;
    MatchResultRow r;
    r.left_team = "Cyrus2018";
    r.right_team = "Helios2017";
    r.left_score = 2;
    r.right_score = 1;
    c.match_result = r;
    c.artifacts.push_back(
        {0, "match.rcg.gz", 123, std::string(64, 'a'), "artifacts/1/match.rcg.gz", 0});
    return c;
  }

  int64_t Count(const std::string& table) {
    Result<Statement> st = store_->database().Prepare("SELECT count(*) FROM " + table);
    EXPECT_TRUE(st.ok());
    EXPECT_TRUE(*st->Step());
    return st->Int(0);
  }

  testing::TempDir dir_;
  std::unique_ptr<Store> store_;
};

TEST_F(StoreTest, CreateBatchQueuesItsTasks) {
  int64_t b = MakeBatch(5);
  Result<Progress> p = store_->GetProgress(b);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kQueued), 5);
  EXPECT_EQ(p->Total(), 5);
  Result<BatchRow> row = store_->GetBatch(b);
  ASSERT_TRUE(row.ok());
  EXPECT_EQ(row->label, "nightly-demo");
  EXPECT_FALSE(row->finished_at.has_value());
  EXPECT_EQ(store_->GetBatch(b + 100).status().code(), StatusCode::kNotFound);
}

TEST_F(StoreTest, LeasesInPriorityThenCreationOrderAndByKind) {
  int64_t low = MakeBatch(3);
  int64_t high = MakeBatch(2, 2, /*priority=*/5);
  ASSERT_TRUE(store_->EnqueueTasks(low, {{TaskKind::kExtract, 0, 0, "{}", 2}}, 1000).ok());
  std::vector<TaskRow> got = Lease(3, 2000);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].batch_id, high);
  EXPECT_EQ(got[1].batch_id, high);
  EXPECT_EQ(got[2].batch_id, low);
  EXPECT_EQ(got[2].seq, 0);
  EXPECT_EQ(got[0].attempts, 1);
  EXPECT_EQ(got[0].lease_owner, "w1");
  EXPECT_EQ(got[0].lease_expires_at, 2000 + kLease);
  EXPECT_NE(got[0].attempt_id, got[1].attempt_id);
  // An extract-only worker gets only the extract task.
  std::vector<TaskRow> ex = Lease(5, 2000, {TaskKind::kExtract}, "w2");
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0].kind, TaskKind::kExtract);
  // No train tasks exist: nothing for a train-only worker.
  EXPECT_TRUE(Lease(5, 2000, {TaskKind::kTrain}).empty());
  EXPECT_TRUE(Lease(0, 2000).empty());
}

TEST_F(StoreTest, CompletionStoresResultAndArtifactsOnce) {
  int64_t b = MakeBatch(1);
  TaskRow t = Lease(1, 2000).at(0);
  Result<TaskState> st = store_->Complete(Success(t, 3000));
  ASSERT_TRUE(st.ok()) << st.status().ToString();
  EXPECT_EQ(*st, TaskState::kDone);
  Result<std::vector<MatchResultRow>> results = store_->ListMatchResults(b);
  ASSERT_TRUE(results.ok());
  ASSERT_EQ(results->size(), 1u);
  EXPECT_EQ((*results)[0].left_score, 2);
  EXPECT_EQ((*results)[0].outcome, MatchOutcome::kCompleted);
  EXPECT_EQ(store_->ListArtifacts(t.id)->size(), 1u);
  // The batch is finished with its last task.
  EXPECT_EQ(store_->GetBatch(b)->finished_at, 3000);

  // A duplicate completion is refused and stores nothing.
  Result<TaskState> again = store_->Complete(Success(t, 3100));
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(again.status().message(), HasSubstr("stale attempt"));
  EXPECT_EQ(Count("match_results"), 1);
  EXPECT_EQ(Count("artifacts"), 1);
}

TEST_F(StoreTest, HeartbeatExtendsLeaseAndStaleOnesAreRefused) {
  MakeBatch(1);
  TaskRow t = Lease(1, 2000).at(0);
  ASSERT_TRUE(store_->Heartbeat(t.id, *t.attempt_id, 20'000, kLease).ok());
  // The original expiry (32000) has passed, but the heartbeat moved it to 50000.
  EXPECT_TRUE(store_->ExpireLeases(40'000)->empty());
  EXPECT_EQ(store_->Heartbeat(t.id, "bogus", 21'000, kLease).code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(store_->Heartbeat(t.id + 99, "x", 21'000, kLease).code(), StatusCode::kNotFound);
}

TEST_F(StoreTest, AWorkersLeasesAreRenewedAtOnceAndEachRefusalSaysWhy) {
  const int64_t b = MakeBatch(3);
  const std::vector<TaskRow> held = Lease(3, 2000);
  ASSERT_EQ(held.size(), 3u);
  const int64_t other = MakeBatch(1);
  const TaskRow cancelled = Lease(1, 2100).at(0);
  ASSERT_EQ(cancelled.batch_id, other);
  ASSERT_EQ(*store_->CancelBatch(other, 2200), 1);

  Result<std::vector<Status>> r = store_->RenewLeases({{held[0].id, *held[0].attempt_id},
                                                       {held[1].id, "stale"},
                                                       {cancelled.id, *cancelled.attempt_id},
                                                       {held[2].id, *held[2].attempt_id},
                                                       {held[2].id + 99, "x"}},
                                                      20'000, kLease);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 5u);
  EXPECT_TRUE((*r)[0].ok());
  EXPECT_EQ((*r)[1].code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT((*r)[1].message(), HasSubstr("stale attempt"));
  EXPECT_EQ((*r)[2].code(), StatusCode::kCancelled);
  EXPECT_TRUE((*r)[3].ok());
  EXPECT_EQ((*r)[4].code(), StatusCode::kNotFound);
  // The renewed leases moved to 50000; the one not renewed expires at 32000.
  EXPECT_EQ(store_->GetTask(held[0].id)->lease_expires_at, 20'000 + kLease);
  EXPECT_EQ(store_->GetTask(held[2].id)->lease_expires_at, 20'000 + kLease);
  EXPECT_EQ(*store_->ExpireLeases(40'000), std::vector<int64_t>{held[1].id});
  EXPECT_EQ(store_->GetProgress(b)->Count(TaskKind::kMatch, TaskState::kLeased), 2);
  EXPECT_TRUE(store_->RenewLeases({}, 41'000, kLease)->empty());
}

TEST_F(StoreTest, ExpiredLeaseRequeuesAndLateCompletionIsRefused) {
  int64_t b = MakeBatch(1, /*max_attempts=*/2);
  TaskRow first = Lease(1, 2000).at(0);
  Result<std::vector<int64_t>> expired = store_->ExpireLeases(2000 + kLease);
  ASSERT_TRUE(expired.ok());
  EXPECT_EQ(*expired, std::vector<int64_t>{first.id});
  TaskRow row = *store_->GetTask(first.id);
  EXPECT_EQ(row.state, TaskState::kQueued);
  EXPECT_THAT(row.last_error.value_or(""), HasSubstr("lease of w1 expired"));

  TaskRow second = Lease(1, 40'000, {TaskKind::kMatch}, "w2").at(0);
  EXPECT_EQ(second.id, first.id);
  EXPECT_EQ(second.attempts, 2);
  EXPECT_NE(second.attempt_id, first.attempt_id);

  // The first worker comes back late: refused, nothing stored.
  Result<TaskState> late = store_->Complete(Success(first, 41'000));
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(Count("match_results"), 0);
  EXPECT_EQ(Count("artifacts"), 0);

  // The current attempt completes.
  ASSERT_TRUE(store_->Complete(Success(second, 42'000)).ok());
  EXPECT_EQ(store_->ListMatchResults(b)->size(), 1u);

  // With the budget spent, an expiry fails the task.
  int64_t b2 = MakeBatch(1, /*max_attempts=*/1);
  TaskRow only = Lease(1, 50'000).at(0);
  EXPECT_EQ(only.batch_id, b2);
  ASSERT_TRUE(store_->ExpireLeases(50'000 + kLease).ok());
  EXPECT_EQ(store_->GetTask(only.id)->state, TaskState::kFailed);
  EXPECT_EQ(store_->GetBatch(b2)->finished_at, 50'000 + kLease);
}

TEST_F(StoreTest, FailuresRetryUntilTheBudgetIsSpent) {
  int64_t b = MakeBatch(1, /*max_attempts=*/2);
  TaskRow t1 = Lease(1, 2000).at(0);
  Completion fail = Success(t1, 3000);
  fail.success = false;
  fail.error = "server_failed: exit 1";
  fail.match_result->outcome = MatchOutcome::kServerFailed;
  EXPECT_EQ(*store_->Complete(fail), TaskState::kQueued);
  EXPECT_EQ(Count("match_results"), 0);  // not the last attempt: no result kept

  TaskRow t2 = Lease(1, 4000).at(0);
  fail.attempt_id = *t2.attempt_id;
  fail.now = 5000;
  EXPECT_EQ(*store_->Complete(fail), TaskState::kFailed);
  TaskRow row = *store_->GetTask(t2.id);
  EXPECT_EQ(row.last_error, "server_failed: exit 1");
  // The last attempt's outcome is kept; its artifacts are not.
  ASSERT_EQ(store_->ListMatchResults(b)->size(), 1u);
  EXPECT_EQ(store_->ListMatchResults(b)->at(0).outcome, MatchOutcome::kServerFailed);
  EXPECT_EQ(Count("artifacts"), 0);

  // retry gives it a fresh budget.
  EXPECT_EQ(*store_->RetryFailed(b, 6000), 1);
  EXPECT_EQ(Count("match_results"), 0);
  TaskRow t3 = Lease(1, 7000).at(0);
  EXPECT_EQ(t3.attempts, 1);
  EXPECT_FALSE(store_->GetBatch(b)->finished_at.has_value());
}

TEST_F(StoreTest, FailureInTheMiddleOfACompletionLeavesNothing) {
  int64_t b = MakeBatch(1);
  TaskRow t = Lease(1, 2000).at(0);
  Completion c = Success(t, 3000);
  // The second artifact repeats a name: its insert fails after the task
  // update, the result and the first artifact were written.
  c.artifacts.push_back(c.artifacts[0]);
  Result<TaskState> r = store_->Complete(c);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("artifact match.rcg.gz"));
  EXPECT_EQ(Count("match_results"), 0);
  EXPECT_EQ(Count("artifacts"), 0);
  TaskRow row = *store_->GetTask(t.id);
  EXPECT_EQ(row.state, TaskState::kLeased);
  EXPECT_EQ(row.attempt_id, t.attempt_id);
  EXPECT_FALSE(store_->GetBatch(b)->finished_at.has_value());
  // The same attempt can still complete properly.
  EXPECT_TRUE(store_->Complete(Success(t, 3100)).ok());
}

TEST_F(StoreTest, CancelStopsQueuedAndLeasedTasks) {
  int64_t b = MakeBatch(3);
  TaskRow t = Lease(1, 2000).at(0);
  ASSERT_TRUE(store_->Complete(Success(t, 2500)).ok());
  TaskRow running = Lease(1, 2600).at(0);
  EXPECT_EQ(*store_->CancelBatch(b, 3000), 2);
  EXPECT_EQ(store_->Heartbeat(running.id, *running.attempt_id, 3100, kLease).code(),
            StatusCode::kCancelled);
  EXPECT_EQ(store_->Complete(Success(running, 3200)).status().code(), StatusCode::kCancelled);
  Result<Progress> p = store_->GetProgress(b);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kDone), 1);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kCancelled), 2);
  EXPECT_EQ(store_->GetBatch(b)->cancelled_at, 3000);
  EXPECT_EQ(store_->GetBatch(b)->finished_at, 3000);
  EXPECT_TRUE(Lease(5, 4000).empty());
  EXPECT_EQ(store_->EnqueueTasks(b, {{TaskKind::kExtract, 0, 0, "{}", 1}}, 5000).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST_F(StoreTest, ReleaseReturnsTaskWithoutSpendingAnAttempt) {
  MakeBatch(1, /*max_attempts=*/1);
  TaskRow t = Lease(1, 2000).at(0);
  ASSERT_TRUE(store_->Release(t.id, *t.attempt_id, 2500).ok());
  TaskRow again = Lease(1, 3000).at(0);
  EXPECT_EQ(again.attempts, 1);
  EXPECT_EQ(store_->Release(t.id, *t.attempt_id, 3100).code(), StatusCode::kFailedPrecondition);
}

TEST_F(StoreTest, FollowUpTasksReopenAFinishedBatch) {
  int64_t b = MakeBatch(1);
  TaskRow t = Lease(1, 2000).at(0);
  ASSERT_TRUE(store_->Complete(Success(t, 2500)).ok());
  EXPECT_TRUE(store_->GetBatch(b)->finished_at.has_value());
  EXPECT_EQ(*store_->EnqueueTasks(b, {{TaskKind::kExtract, 0, 0, "{\"first\": 1}", 2}}, 2600), 1);
  EXPECT_FALSE(store_->GetBatch(b)->finished_at.has_value());
  // seq is unique per batch and kind: a task the batch has is kept as it is.
  EXPECT_EQ(*store_->EnqueueTasks(b,
                                  {{TaskKind::kExtract, 0, 0, "{}", 2},
                                   {TaskKind::kExtract, 1, 0, "{\"second\": 1}", 2}},
                                  2700),
            1);
  Result<std::vector<TaskRow>> extracts = store_->ListTasks(b, TaskKind::kExtract);
  ASSERT_TRUE(extracts.ok());
  ASSERT_EQ(extracts->size(), 2u);
  EXPECT_EQ(extracts->at(0).payload, "{\"first\": 1}");

  TaskRow ex = Lease(1, 3000, {TaskKind::kExtract}).at(0);
  Completion c;
  c.task_id = ex.id;
  c.attempt_id = *ex.attempt_id;
  c.now = 3500;
  c.shards.push_back({0, 0, "Helios2017", FeatureLevel::kHigh, 812, "artifacts/2/high.csv", 0});
  ASSERT_TRUE(store_->Complete(c).ok());
  Result<std::vector<ShardRow>> shards =
      store_->ListShards(std::string("Helios2017"), FeatureLevel::kHigh);
  ASSERT_TRUE(shards.ok());
  ASSERT_EQ(shards->size(), 1u);
  EXPECT_EQ((*shards)[0].samples, 812);
  EXPECT_EQ((*shards)[0].batch_id, b);
  EXPECT_TRUE(store_->ListShards(std::string("Helios2017"), FeatureLevel::kLow)->empty());
}

TEST_F(StoreTest, FollowUpsTheBatchHasAlreadyLeaveItFinished) {
  int64_t b = MakeBatch(1);
  ASSERT_TRUE(store_->Complete(Success(Lease(1, 2000).at(0), 2500)).ok());
  ASSERT_EQ(*store_->EnqueueTasks(b, {{TaskKind::kExtract, 0, 0, "{}", 2}}, 2600), 1);
  ASSERT_TRUE(store_->Complete(Success(Lease(1, 3000, {TaskKind::kExtract}).at(0), 3500)).ok());
  ASSERT_EQ(store_->GetBatch(b)->finished_at, 3500);
  EXPECT_EQ(*store_->EnqueueTasks(b, {{TaskKind::kExtract, 0, 0, "{}", 2}}, 4000), 0);
  EXPECT_EQ(store_->GetBatch(b)->finished_at, 3500);
  EXPECT_EQ(store_->GetProgress(b)->Count(TaskKind::kExtract, TaskState::kDone), 1);
}

TEST_F(StoreTest, StateSurvivesReopening) {
  int64_t b = MakeBatch(2);
  TaskRow t = Lease(1, 2000).at(0);
  ASSERT_TRUE(store_->Complete(Success(t, 2500)).ok());
  store_.reset();
  Result<std::unique_ptr<Store>> s = Store::Open(dir_.File("kickoff.db"));
  ASSERT_TRUE(s.ok());
  Result<Progress> p = (*s)->GetProgress(b);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kDone), 1);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kQueued), 1);
  EXPECT_EQ((*s)->ListBatches(std::string("nightly-demo"), 10)->size(), 1u);
  EXPECT_TRUE((*s)->ListBatches(std::string("other"), 10)->empty());
}

// A batch of `matches` with a sequential test over the first `in_test`.
int64_t MakeTestBatch(Store& store, int matches, int in_test, int64_t max_attempts) {
  NewBatch b;
  b.name = "sprt";
  b.spec = R"({"name": "sprt"})";
  for (int i = 0; i < matches; ++i) {
    NewTask t{TaskKind::kMatch, i, 0, "{}", max_attempts};
    t.in_test = i < in_test;
    b.tasks.push_back(t);
  }
  Result<int64_t> id = store.CreateBatch(b, 1000);
  EXPECT_TRUE(id.ok()) << id.status().ToString();
  return *id;
}

TEST_F(StoreTest, ADecisionStopsTheTestsQueuedMatchesOnce) {
  const int64_t b = MakeTestBatch(*store_, 6, 4, 2);
  std::vector<TaskRow> running = Lease(2, 2000);  // tasks 0 and 1, both in the test
  ASSERT_EQ(running.size(), 2u);
  EXPECT_TRUE(running[0].in_test);
  Result<std::optional<std::string>> none = store_->GetSequentialDecision(b);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());

  Result<bool> first = store_->DecideSequential(b, R"({"verdict": "H1"})", 3000);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_TRUE(*first);
  Result<Progress> p = store_->GetProgress(b);
  // Tasks 2 and 3 were queued in the test; 4 and 5 are not in it; the two
  // running ones go on.
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kNotNeeded), 2);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kQueued), 2);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kLeased), 2);
  // Once only: a second decision changes nothing and keeps the first.
  Result<bool> again = store_->DecideSequential(b, R"({"verdict": "H0"})", 3100);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(*again);
  EXPECT_EQ(**store_->GetSequentialDecision(b), R"({"verdict": "H1"})");

  // A running test match that completes is kept; one that fails would go
  // back to the queue, but is not needed any more.
  ASSERT_TRUE(store_->Complete(Success(running[0], 3200)).ok());
  Completion fail;
  fail.task_id = running[1].id;
  fail.attempt_id = *running[1].attempt_id;
  fail.success = false;
  fail.error = "team crashed";
  fail.now = 3300;
  Result<TaskState> next = store_->Complete(fail);
  ASSERT_TRUE(next.ok()) << next.status().ToString();
  EXPECT_EQ(*next, TaskState::kNotNeeded);
  p = store_->GetProgress(b);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kDone), 1);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kNotNeeded), 3);
  // What is left to lease is outside the test.
  for (const TaskRow& t : Lease(10, 4000)) {
    EXPECT_FALSE(t.in_test) << t.seq;
  }
}

TEST_F(StoreTest, ExpiredAndGivenBackTestMatchesAreNotNeededOnceDecided) {
  const int64_t b = MakeTestBatch(*store_, 3, 3, 3);
  std::vector<TaskRow> leased = Lease(3, 2000);
  ASSERT_EQ(leased.size(), 3u);
  ASSERT_TRUE(store_->DecideSequential(b, R"({"verdict": "H0"})", 2500).ok());
  ASSERT_TRUE(store_->Release(leased[0].id, *leased[0].attempt_id, 2600).ok());
  EXPECT_EQ(store_->GetTask(leased[0].id)->state, TaskState::kNotNeeded);
  Result<std::vector<int64_t>> expired = store_->ExpireLeases(2000 + kLease + 1);
  ASSERT_TRUE(expired.ok());
  EXPECT_EQ(expired->size(), 2u);
  EXPECT_EQ(store_->GetTask(leased[1].id)->state, TaskState::kNotNeeded);
  EXPECT_EQ(store_->GetTask(leased[2].id)->state, TaskState::kNotNeeded);
  // Nothing is open any more: the batch has finished.
  EXPECT_TRUE(store_->GetBatch(b)->finished_at.has_value());
}

TEST_F(StoreTest, ARetryLeavesTheFailedMatchesOfADecidedTest) {
  const int64_t b = MakeTestBatch(*store_, 2, 1, 1);
  for (const TaskRow& t : Lease(2, 2000)) {
    Completion fail;
    fail.task_id = t.id;
    fail.attempt_id = *t.attempt_id;
    fail.success = false;
    fail.error = "server failed";
    fail.now = 2100;
    ASSERT_TRUE(store_->Complete(fail).ok());
  }
  ASSERT_TRUE(store_->DecideSequential(b, R"({"verdict": "H1"})", 2200).ok());
  Result<int64_t> n = store_->RetryFailed(b, 2300);
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  EXPECT_EQ(*n, 1);  // the match outside the test only
  Result<Progress> p = store_->GetProgress(b);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kFailed), 1);
  EXPECT_EQ(p->Count(TaskKind::kMatch, TaskState::kQueued), 1);
}

TEST_F(StoreTest, WithoutADecisionTestMatchesRetryAsAnyOther) {
  MakeTestBatch(*store_, 1, 1, 2);
  TaskRow t = Lease(1, 2000).at(0);
  Completion fail;
  fail.task_id = t.id;
  fail.attempt_id = *t.attempt_id;
  fail.success = false;
  fail.error = "stalled";
  fail.now = 2100;
  EXPECT_EQ(*store_->Complete(fail), TaskState::kQueued);
}

}  // namespace
}  // namespace kickoff::db
