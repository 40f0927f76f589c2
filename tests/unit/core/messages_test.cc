#include "core/messages.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace kickoff::msg {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

json GoodTask(int64_t id, const std::string& attempt) {
  return {{"id", id},
          {"batch", 1},
          {"kind", "match"},
          {"attempt", 1},
          {"attempt_id", attempt},
          {"lease_expires_at", 1000},
          {"payload", json::object()}};
}

TEST(MessagesTest, LeaseReplyRoundTrip) {
  LeaseReply r;
  r.lease_ms = 60000;
  r.tasks.push_back({7, 2, TaskKind::kTrain, 3, "7-3-ab", 123, {{"team", "T"}}});
  Result<LeaseReply> back = LeaseReply::FromJson(r.ToJson(), "lease reply");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->tasks.size(), 1u);
  EXPECT_EQ(back->tasks[0].id, 7);
  EXPECT_EQ(back->tasks[0].kind, TaskKind::kTrain);
  EXPECT_EQ(back->tasks[0].attempt_id, "7-3-ab");
  EXPECT_EQ(back->tasks[0].payload["team"], "T");
  EXPECT_TRUE(back->refused.empty());
}

// The shapes that made the worker abort (issue 19): the reply itself is
// refused with the pointer, or the one task goes to `refused`.
TEST(MessagesTest, LeaseRepliesTheWorkerDoesNotExpectAreRefusedWithWhere) {
  struct Case {
    json reply;
    std::string error;  // of the whole reply; "" when only tasks are refused
  };
  const std::vector<Case> whole = {
      {json::array(), "lease reply: /: must be an object, not array"},
      {{{"tasks", 3}, {"lease_ms", 1000}}, "lease reply: /tasks: must be an array"},
      {{{"tasks", json::array()}, {"lease_ms", "1000"}},
       "lease reply: /lease_ms: must be a positive integer"},
      {{{"tasks", json::array()}}, "lease reply: /: missing key \"lease_ms\""},
      {{{"lease_ms", 1000}}, "lease reply: /: missing key \"tasks\""},
      {{{"tasks", json::array()}, {"lease_ms", 0}}, "/lease_ms: must be a positive integer"},
  };
  for (const Case& c : whole) {
    Result<LeaseReply> r = LeaseReply::FromJson(c.reply, "lease reply");
    ASSERT_FALSE(r.ok()) << c.reply.dump();
    EXPECT_THAT(r.status().message(), HasSubstr(c.error)) << c.reply.dump();
  }

  struct TaskCase {
    json task;
    std::string error;
    bool reportable;
  };
  json no_id = GoodTask(1, "1-1-a");
  no_id.erase("id");
  json string_id = GoodTask(1, "1-1-a");
  string_id["id"] = "1";
  json huge_id = GoodTask(1, "1-1-a");
  huge_id["id"] = 1e20;  // a number, not an integer: never task -9223372036854775808
  json unsigned_id = GoodTask(1, "1-1-a");
  unsigned_id["id"] = uint64_t{18446744073709551615u};
  json no_attempt = GoodTask(1, "1-1-a");
  no_attempt.erase("attempt_id");
  json bad_kind = GoodTask(1, "1-1-a");
  bad_kind["kind"] = "dance";
  json payload_array = GoodTask(1, "1-1-a");
  payload_array["payload"] = json::array();
  json extra = GoodTask(1, "1-1-a");
  extra["surprise"] = true;
  const std::vector<TaskCase> tasks = {
      {no_id, "/tasks/0: missing key \"id\"", false},
      {string_id, "/tasks/0/id: must be a positive integer", false},
      {huge_id, "/tasks/0/id: must be a positive integer", false},
      {unsigned_id, "/tasks/0/id: must be a positive integer", false},
      {no_attempt, "/tasks/0: missing key \"attempt_id\"", false},
      {bad_kind, "/tasks/0/kind: unknown task kind \"dance\"", true},
      {payload_array, "/tasks/0/payload: must be an object, not array", true},
      {extra, "/tasks/0/surprise: unknown key", true},
      {json(5), "/tasks/0: must be an object, not integer", false},
  };
  for (const TaskCase& c : tasks) {
    json reply = {{"tasks", {c.task, GoodTask(2, "2-1-b")}}, {"lease_ms", 1000}};
    Result<LeaseReply> r = LeaseReply::FromJson(reply, "lease reply");
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    ASSERT_EQ(r->tasks.size(), 1u) << c.task.dump();  // the good one still runs
    EXPECT_EQ(r->tasks[0].id, 2);
    ASSERT_EQ(r->refused.size(), 1u) << c.task.dump();
    EXPECT_THAT(r->refused[0].reason, HasSubstr(c.error)) << c.task.dump();
    EXPECT_EQ(r->refused[0].reportable, c.reportable) << c.task.dump();
  }
}

TEST(MessagesTest, ATaskRepeatedInOneReplyRunsOnce) {
  json reply = {{"tasks", {GoodTask(1, "1-1-a"), GoodTask(1, "1-1-a"), GoodTask(3, "1-1-a")}},
                {"lease_ms", 1000}};
  Result<LeaseReply> r = LeaseReply::FromJson(reply, "lease reply");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->tasks.size(), 1u);
  ASSERT_EQ(r->refused.size(), 2u);
  for (const RefusedTask& bad : r->refused) {
    EXPECT_FALSE(bad.reportable);  // reporting it would fail the one that runs
    EXPECT_THAT(bad.reason, HasSubstr("repeats the id or attempt_id of an earlier task"));
  }
}

// Two accepted tasks of one attempt (review of issue 39): the first was moved
// into the reply before its attempt_id was recorded, so the second ran too.
TEST(MessagesTest, ASecondTaskWithTheAttemptIdOfAnAcceptedOneIsRefused) {
  json reply = {{"tasks", {GoodTask(1, "1-1-a"), GoodTask(2, "1-1-a")}}, {"lease_ms", 1000}};
  Result<LeaseReply> r = LeaseReply::FromJson(reply, "lease reply");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->tasks.size(), 1u);
  EXPECT_EQ(r->tasks[0].id, 1);
  ASSERT_EQ(r->refused.size(), 1u);
  EXPECT_EQ(r->refused[0].id, 2);
  EXPECT_FALSE(r->refused[0].reportable);
  EXPECT_THAT(r->refused[0].reason,
              HasSubstr("lease reply: /tasks/1: repeats the id or attempt_id of an earlier task"));
}

TEST(MessagesTest, MatchResultOutcomesThatAreNotOneAreRefused) {
  for (const json& outcome : {json(5), json(nullptr), json("exploded"), json::array()}) {
    Diagnostics diag("body");
    auto m = MatchResult::FromJson({{"outcome", outcome}}, "/result", diag);
    EXPECT_FALSE(m.has_value()) << outcome.dump();
    EXPECT_THAT(diag.ToStatus().message(), HasSubstr("/result/outcome")) << outcome.dump();
  }
  Diagnostics diag("body");
  auto m = MatchResult::FromJson({{"outcome", "completed"}, {"left_score", 2}}, "/result", diag);
  EXPECT_FALSE(m.has_value());
  EXPECT_THAT(diag.ToStatus().message(),
              HasSubstr("\"left_score\" and \"right_score\" come together"));
  Diagnostics neg("body");
  EXPECT_FALSE(MatchResult::FromJson(
      {{"outcome", "completed"}, {"left_score", -1}, {"right_score", 0}}, "/result", neg));
  EXPECT_THAT(neg.ToStatus().message(), HasSubstr("/result/left_score: must not be negative"));
  Diagnostics ok("body");
  MatchResult good;
  good.outcome = MatchOutcome::kInvalid;
  good.left_score = 1;
  good.right_score = 0;
  good.validity = {{"players", "10+11"}};
  auto back = MatchResult::FromJson(good.ToJson(), "/result", ok);
  ASSERT_TRUE(back.has_value()) << ok.ToStatus().ToString();
  EXPECT_EQ(back->outcome, MatchOutcome::kInvalid);
  EXPECT_EQ(back->left_score, 1);
  EXPECT_EQ(back->validity["players"], "10+11");
}

TEST(MessagesTest, TrainResultsNeedNumbersForTop1AndTop2) {
  json model = {
      {"artifact", "m"}, {"samples", 3}, {"metrics", {{"top1", 0.5}, {"top2", 0.7}, {"x", 1}}}};
  Diagnostics diag("body");
  auto t = TrainResult::FromJson({{"model", model}}, "/result", diag);
  ASSERT_TRUE(t.has_value()) << diag.ToStatus().ToString();
  EXPECT_EQ(t->top1, 0.5);
  EXPECT_EQ(t->metrics["x"], 1);  // the trainer's report is kept
  model["metrics"].erase("top1");
  Diagnostics missing("body");
  EXPECT_FALSE(TrainResult::FromJson({{"model", model}}, "/result", missing));
  EXPECT_THAT(missing.ToStatus().message(),
              HasSubstr("/result/model/metrics: missing key \"top1\""));
}

// The message of what FromJson refuses.
template <typename T>
std::string Refusal(const json& j) {
  Result<T> r = T::FromJson(j, "body");
  return r.ok() ? "accepted" : r.status().message();
}

TEST(MessagesTest, AWorkersHeartbeatAndItsReplyAreReadStrictly) {
  WorkerHeartbeat beat{"host-1/1", {{7, "7-1-a"}, {9, "9-2-b"}}};
  Result<WorkerHeartbeat> back = WorkerHeartbeat::FromJson(beat.ToJson(), "body");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->worker, "host-1/1");
  ASSERT_EQ(back->leases.size(), 2u);
  EXPECT_EQ(back->leases[1].task, 9);
  EXPECT_EQ(back->leases[1].attempt_id, "9-2-b");

  const json lease = {{"task", 7}, {"attempt_id", "a"}};
  EXPECT_THAT(Refusal<WorkerHeartbeat>({{"worker", ""}, {"leases", json::array()}}),
              HasSubstr("body: /worker: must not be empty"));
  EXPECT_THAT(Refusal<WorkerHeartbeat>({{"worker", "w"}, {"leases", lease}}),
              HasSubstr("/leases: must be an array"));
  EXPECT_THAT(Refusal<WorkerHeartbeat>({{"worker", "w"}, {"leases", {lease, lease}}}),
              HasSubstr("/leases/1/task: task 7 is listed twice"));
  EXPECT_THAT(
      Refusal<WorkerHeartbeat>({{"worker", "w"}, {"leases", {{{"task", 0}, {"attempt_id", "a"}}}}}),
      HasSubstr("/leases/0/task: must be a positive integer"));
  EXPECT_THAT(
      Refusal<WorkerHeartbeat>({{"worker", "w"}, {"leases", {{{"task", 3}, {"attempt_id", ""}}}}}),
      HasSubstr("/leases/0/attempt_id: must be 1 to 256 bytes"));
  EXPECT_THAT(Refusal<WorkerHeartbeat>({{"worker", "w"}, {"leases", {{{"task", 3}}}}}),
              HasSubstr("/leases/0: missing key \"attempt_id\""));
  EXPECT_THAT(Refusal<WorkerHeartbeat>({{"worker", "w"}, {"leases", {lease}}, {"x", 1}}),
              HasSubstr("unknown key"));
  json many = json::array();
  for (int i = 1; i <= 4097; ++i) {
    many.push_back({{"task", i}, {"attempt_id", "a"}});
  }
  EXPECT_THAT(Refusal<WorkerHeartbeat>({{"worker", "w"}, {"leases", many}}),
              HasSubstr("/leases: must have at most 4096 elements, not 4097"));

  WorkerHeartbeatReply reply{60'000, {7}, {{9, "gone", "task 9 was cancelled"}}};
  Result<WorkerHeartbeatReply> r = WorkerHeartbeatReply::FromJson(reply.ToJson(), "body");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->renewed, std::vector<int64_t>{7});
  ASSERT_EQ(r->refused.size(), 1u);
  EXPECT_EQ(r->refused[0].code(), StatusCode::kCancelled);
  EXPECT_EQ(r->refused[0].detail, "task 9 was cancelled");
  json bad = reply.ToJson();
  bad["refused"][0]["error"] = "late";
  EXPECT_THAT(Refusal<WorkerHeartbeatReply>(bad),
              HasSubstr("/refused/0/error: must be gone, conflict or not_found, not \"late\""));
  bad = reply.ToJson();
  bad["renewed"] = {7, "8"};
  EXPECT_THAT(Refusal<WorkerHeartbeatReply>(bad),
              HasSubstr("/renewed/1: must be a positive integer"));
  EXPECT_EQ(LeaseRefusal::ErrorOf(StatusCode::kFailedPrecondition), "conflict");
  EXPECT_EQ((LeaseRefusal{1, "conflict", ""}.code()), StatusCode::kFailedPrecondition);
  EXPECT_EQ(LeaseRefusal::ErrorOf(StatusCode::kInternal), std::nullopt);
}

// j with key set to value.
json With(json j, const std::string& key, json value) {
  j[key] = std::move(value);
  return j;
}

TEST(MessagesTest, SharedArtifactsOfACompletionAreReadStrictlyWithPointers) {
  const std::string sha(64, 'a');
  Completion c{"1-1-a",      true,
               "",           {"game.rcl.gz"},
               std::nullopt, {SharedArtifact{"game.rcg.gz", "b1/t1/1-1-a/game.rcg.gz", 12, sha}}};
  Result<Completion> back = Completion::FromJson(c.ToJson(), "body");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->shared_artifacts.size(), 1u);
  EXPECT_EQ(back->shared_artifacts[0].path, "b1/t1/1-1-a/game.rcg.gz");
  EXPECT_EQ(back->shared_artifacts[0].size, 12);
  EXPECT_EQ(back->ToJson(), c.ToJson());
  auto error_of = [](json shared, const std::vector<std::string>& uploaded = {}) {
    json body = {{"attempt_id", "a"}, {"success", true}, {"shared_artifacts", std::move(shared)}};
    if (!uploaded.empty()) {
      body["artifacts"] = uploaded;
    }
    return Completion::FromJson(body, "body").status().message();
  };
  const json ok = {{"name", "n"}, {"path", "b1/t1/a/n"}, {"size", 1}, {"sha256", sha}};
  EXPECT_THAT(error_of(json::array({With(ok, "size", -1)})),
              HasSubstr("body: /shared_artifacts/0/size: must not be negative"));
  EXPECT_THAT(error_of(json::array({With(ok, "sha256", std::string(64, 'A'))})),
              HasSubstr("/shared_artifacts/0/sha256: must be 64 lowercase hex digits"));
  EXPECT_THAT(error_of(json::array({With(ok, "path", "")})),
              HasSubstr("/shared_artifacts/0/path: must be 1 to 1024 bytes"));
  EXPECT_THAT(error_of(json::array({ok, ok})),
              HasSubstr("/shared_artifacts/1/name: \"n\" is named twice"));
  EXPECT_THAT(error_of(json::array({ok}), {"n"}),
              HasSubstr("/shared_artifacts/0/name: \"n\" is named twice"));
  EXPECT_THAT(error_of(json::array({With(ok, "extra", 1)})),
              HasSubstr("/shared_artifacts/0/extra"));
  EXPECT_THAT(error_of(json::object()), HasSubstr("/shared_artifacts: must be an array"));
  json many = json::array();
  for (size_t i = 0; i <= Completion::kMaxSharedArtifacts; ++i) {
    many.push_back(With(ok, "name", "n" + std::to_string(i)));
  }
  EXPECT_THAT(error_of(many), HasSubstr("/shared_artifacts: must be an array of at most 256"));
}

TEST(MessagesTest, WhereAnArtifactIsAndTheHealthAreReadStrictly) {
  const std::string sha(64, 'b');
  ArtifactInfo shared{"game.rcg.gz", 3, sha, "shared", "b1/t2/x/game.rcg.gz", "size"};
  Result<ArtifactInfo> back = ArtifactInfo::FromJson(shared.ToJson(), "artifact info");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->path, shared.path);
  EXPECT_EQ(back->ToJson(), shared.ToJson());
  json no_path = shared.ToJson();
  no_path.erase("path");
  EXPECT_THAT(ArtifactInfo::FromJson(no_path, "artifact info").status().message(),
              HasSubstr("missing key \"path\""));
  EXPECT_THAT(ArtifactInfo::FromJson(With(shared.ToJson(), "location", "s3"), "artifact info")
                  .status()
                  .message(),
              HasSubstr("/location: must be \"data\" or \"shared\""));
  Result<Health> h = Health::FromJson({{"ok", true}, {"artifact_root", "abc"}}, "health");
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->artifact_root, "abc");
  EXPECT_TRUE(Health::FromJson({{"ok", true}}, "health").ok());
  EXPECT_FALSE(Health::FromJson({{"ok", true}, {"artifact_root", 5}}, "health").ok());
}

TEST(MessagesTest, CompletionsAndSmallRepliesAreReadStrictly) {
  Completion c{"1-1-a", false, "why", {"game.rcg.gz"}, json{{"outcome", "team_failed"}}, {}};
  Result<Completion> back = Completion::FromJson(c.ToJson(), "body");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->error, "why");
  EXPECT_EQ(back->artifacts, std::vector<std::string>{"game.rcg.gz"});
  EXPECT_THAT(
      Completion::FromJson({{"attempt_id", "a"}, {"success", "yes"}}, "body").status().message(),
      HasSubstr("body: /success: must be true or false"));
  EXPECT_THAT(Completion::FromJson({{"attempt_id", "a"}, {"success", true}, {"result", 5}}, "body")
                  .status()
                  .message(),
              HasSubstr("body: /result: must be an object, not integer"));
  EXPECT_THAT(AttemptRef::FromJson({{"attempt_id", 5}}, "body").status().message(),
              HasSubstr("/attempt_id: must be a string"));
  EXPECT_THAT(HeartbeatReply::FromJson({{"ok", true}, {"lease_ms", "5"}}, "heartbeat reply")
                  .status()
                  .message(),
              HasSubstr("/lease_ms: must be a positive integer"));
  EXPECT_THAT(
      UploadState::FromJson({{"name", "a"}, {"received", 3}, {"complete", true}}, "upload state")
          .status()
          .message(),
      HasSubstr("missing key \"sha256\""));
  Result<UploadState> u =
      UploadState::FromJson(UploadState{"a", 3, false, ""}.ToJson(), "upload state");
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->received, 3);
  Result<LeaseRequest> lr = LeaseRequest::FromJson(
      {{"worker", "w"}, {"kinds", {"match", "match", "train"}}, {"slots", 2}}, "body");
  ASSERT_TRUE(lr.ok());
  EXPECT_EQ(lr->kinds.size(), 2u);  // named twice, asked for once
}

// The read API's views: what kickoffd writes, the CLI reads back the same;
// what it cannot read is named by pointer; keys it does not know are left.
TEST(MessagesTest, TheReadApiViewsRoundTripAndNameWhatIsWrong) {
  BatchList list;
  list.batches.push_back({7, "exp", "nightly", 100, std::nullopt, false, 4, 6, 2, 1, 120.5, 60.0});
  list.batches.push_back({6, "old", std::nullopt, 90, 95, true, 2, 2, 1, 0, std::nullopt, {}});
  Result<BatchList> back = BatchList::FromJson(list.ToJson(), "the batch list");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->batches.size(), 2u);
  EXPECT_EQ(back->batches[0].label, "nightly");
  EXPECT_EQ(back->batches[0].State(), "running");
  EXPECT_EQ(back->batches[0].matches_planned, 6);
  EXPECT_EQ(back->batches[0].matches_per_hour, 120.5);
  EXPECT_EQ(back->batches[0].eta_seconds, 60.0);
  EXPECT_EQ(back->batches[1].label, std::nullopt);
  EXPECT_EQ(back->batches[1].matches_per_hour, std::nullopt);
  EXPECT_EQ(back->batches[1].State(), "cancelled");
  json bad = list.ToJson();
  bad["batches"][1]["id"] = "6";
  bad["batches"][0]["matches_done"] = -1;
  bad["batches"][0]["from_a_newer_kickoffd"] = true;
  EXPECT_EQ(BatchList::FromJson(bad, "the batch list").status().message(),
            "the batch list: /batches/0/matches_done: must not be negative\n"
            "the batch list: /batches/1/id: must be a positive integer");

  BatchStatus st;
  st.id = 7;
  st.name = "exp";
  st.state = "running";
  st.match_tasks = {1, 2, 3, 0, 0};
  st.train_tasks = {0, 1, 0, 0, 0};
  st.matches = {6, 3, 0, 0, 8, 2, 0};
  st.matches_per_hour = 40.5;
  st.spec = {{"name", "exp"}};
  Result<BatchStatus> sb = BatchStatus::FromJson(st.ToJson(), "status");
  ASSERT_TRUE(sb.ok()) << sb.status().ToString();
  EXPECT_EQ(sb->match_tasks.leased, 2);
  EXPECT_EQ(sb->train_tasks.Total(), 1);
  EXPECT_EQ(sb->matches.planned, 8);
  EXPECT_EQ(sb->matches_per_hour, 40.5);
  EXPECT_EQ(sb->eta_seconds, std::nullopt);
  EXPECT_EQ(sb->spec, st.spec);
  json no_tasks = st.ToJson();
  no_tasks.erase("tasks");
  no_tasks["eta_seconds"] = "soon";
  EXPECT_EQ(BatchStatus::FromJson(no_tasks, "status").status().message(),
            "status: /: missing key \"tasks\"\n"
            "status: /eta_seconds: must be a number, not string");

  Result<Submitted> sub = Submitted::FromJson(Submitted{3, "exp", 40, "n"}.ToJson(), "reply");
  ASSERT_TRUE(sub.ok());
  EXPECT_EQ(sub->label, "n");
  Result<BatchChanged> ch = BatchChanged::FromJson(BatchChanged{3, 5}.ToJson("cancelled_tasks"),
                                                   "cancelled_tasks", "reply");
  ASSERT_TRUE(ch.ok());
  EXPECT_EQ(ch->tasks, 5);
  EXPECT_THAT(BatchChanged::FromJson(BatchChanged{3, 5}.ToJson("cancelled_tasks"), "requeued_tasks",
                                     "reply")
                  .status()
                  .message(),
              HasSubstr("missing key \"requeued_tasks\""));
}

TEST(MessagesTest, ASequentialTestInTheStatusRoundTripsAndIsReadStrictly) {
  BatchStatus st;
  st.id = 7;
  st.name = "sprt";
  st.state = "running";
  // A sequential test in the status: it round-trips, and a bad member is
  // named by its pointer.
  SequentialView test;
  test.test = "head_to_head";
  test.candidate = "Cyrus2018";
  test.baseline = "Cyrus2017";
  test.model = "pentanomial";
  test.elo_model = "logistic";
  test.h1 = 50;
  test.alpha = test.beta = 0.05;
  test.llr = 2.97;
  test.lower = -2.94;
  test.upper = 2.94;
  test.units = 106;
  test.units_planned = 500;
  test.matches_counted = 212;
  test.matches_planned = 1000;
  test.counts = {3, 10, 40, 30, 23};
  test.wins = 120;
  test.elo = {60.5, 31.0, 90.2};
  test.verdict = "H1";
  test.decision_llr = 2.97;
  test.decision_units = 106;
  test.decision_matches = 212;
  test.llr_path = {0.1, -0.4, 1.25};
  st.sequential = test;
  st.matches.not_needed = 788;
  Result<BatchStatus> with_test = BatchStatus::FromJson(st.ToJson(), "status");
  ASSERT_TRUE(with_test.ok()) << with_test.status().ToString();
  ASSERT_TRUE(with_test->sequential.has_value());
  EXPECT_EQ(with_test->sequential->ToJson(), test.ToJson());
  EXPECT_EQ(with_test->sequential->llr_path, test.llr_path);
  EXPECT_EQ(with_test->matches.not_needed, 788);
  json bad_test = st.ToJson();
  bad_test["sequential"]["verdict"] = "maybe";
  bad_test["sequential"]["counts"] = {1, 2};
  bad_test["sequential"]["llr_path"][1] = "x";
  EXPECT_EQ(BatchStatus::FromJson(bad_test, "status").status().message(),
            "status: /sequential/counts: must be an array of 3 or 5 counts\n"
            "status: /sequential/verdict: must be H0, H1, inconclusive or empty\n"
            "status: /sequential/llr_path/1: must be a number");
  st.sequential.reset();
  EXPECT_FALSE(BatchStatus::FromJson(st.ToJson(), "status")->sequential.has_value());
}

TEST(MessagesTest, TheSetupAndTheNullTestFlagRoundTripAndAreReadStrictly) {
  BatchList list;
  list.batches.push_back({3, "aa", std::nullopt, 90, 95, false, 2, 2, 2, 0, {}, {}, true});
  Result<BatchList> back = BatchList::FromJson(list.ToJson(), "the batch list");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(back->batches[0].null_test);
  json old = list.ToJson();
  old["batches"][0].erase("null_test");  // from a kickoffd without it
  EXPECT_FALSE(BatchList::FromJson(old, "the batch list")->batches[0].null_test);

  BatchStatus st;
  st.id = 3;
  st.name = "aa";
  st.state = "finished";
  st.setup = BatchSetup{"minisim", "ab12", {{"A", "cd34"}, {"A.twin", "cd34"}}};
  Result<BatchStatus> sb = BatchStatus::FromJson(st.ToJson(), "status");
  ASSERT_TRUE(sb.ok()) << sb.status().ToString();
  ASSERT_TRUE(sb->setup.has_value());
  EXPECT_EQ(sb->setup->server_profile, "minisim");
  EXPECT_EQ(sb->setup->server_digest, "ab12");
  EXPECT_EQ(sb->setup->programs, st.setup->programs);
  json bad = st.ToJson();
  bad["setup"]["programs"]["A"] = 7;
  bad["setup"].erase("server_digest");
  EXPECT_EQ(BatchStatus::FromJson(bad, "status").status().message(),
            "status: /setup: missing key \"server_digest\"\n"
            "status: /setup/programs/A: must be a string, not integer");
  st.setup.reset();
  EXPECT_EQ(st.ToJson()["setup"], nullptr);
  EXPECT_FALSE(BatchStatus::FromJson(st.ToJson(), "status")->setup.has_value());
}

}  // namespace
}  // namespace kickoff::msg
