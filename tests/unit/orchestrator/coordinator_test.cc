#include "orchestrator/coordinator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/failpoint.h"
#include "core/sha256.h"
#include "core/strict_json.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using kickoff::testing::SourcePath;
using nlohmann::json;
using ::testing::HasSubstr;

json Body(bool follow_ups) {
  json spec = *ReadStrictJsonFile(SourcePath("configs/matchups/dataset-helios2017.json"));
  spec["matchups"] = json::array({spec["matchups"][0]});
  spec["matchups"][0]["rounds"] = 1;  // 2 matches
  if (!follow_ups) {
    spec.erase("extract");
    spec.erase("train");
    spec.erase("report");
  }
  spec["train"]["levels"] = {"low"};
  if (!follow_ups) {
    spec.erase("train");
  }
  return {{"spec", spec},
          {"teams", *ReadStrictJsonFile(SourcePath("configs/teams/minisim.json"))},
          {"server", *ReadStrictJsonFile(SourcePath("configs/servers/minisim.json"))}};
}

class CoordinatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto c = Coordinator::Open(dir_.File("data"), {});
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    c_ = std::move(c).value();
  }

  json LeaseAll(const std::string& kind) {
    auto r = c_->Lease(json{{"worker", "w"}, {"kinds", {kind}}, {"slots", 50}}, now_);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    return (*r)["tasks"];
  }

  Result<json> Complete(const json& task, json result = json(), json artifacts = json::array()) {
    json body = {{"attempt_id", task["attempt_id"]}, {"success", true}, {"artifacts", artifacts}};
    if (!result.is_null()) {
      body["result"] = result;
    }
    return c_->Complete(task["id"].get<int64_t>(), body, ++now_);
  }
  void CompleteOk(const json& task, json result = json(), json artifacts = json::array()) {
    auto r = Complete(task, result, artifacts);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
  }
  // Uploads an artifact of the task's attempt.
  void Stage(const json& task, const std::string& name, const std::string& content) {
    auto slot = c_->staging().BeginUpload(task["id"].get<int64_t>(), task["attempt_id"], name,
                                          static_cast<int64_t>(content.size()));
    ASSERT_TRUE(slot.ok()) << slot.status().ToString();
    std::ofstream(slot->path, std::ios::binary) << content;
    auto d = Sha256File(slot->path);
    ASSERT_TRUE(d.ok());
    ASSERT_TRUE(c_->staging().FinishUpload(*slot, *d, d->size, d->sha256).ok());
  }
  // Completes an extract task with one low-level Helios2017 shard.
  void CompleteExtract(const json& task, int64_t samples) {
    const std::string name =
        task["payload"]["log_id"].get<std::string>() + ".HELIOS2017.low.csv.gz";
    Stage(task, name, "shard bytes");
    CompleteOk(
        task,
        {{"shards",
          {{{"team", "Helios2017"}, {"level", "low"}, {"artifact", name}, {"samples", samples}}}}},
        {name});
  }

  // A shard of a sampling the task does not extract is refused, naming it.
  void ExpectPossessionShardRefused(const json& task) {
    const std::string name =
        task["payload"]["log_id"].get<std::string>() + ".HELIOS2017.possession.low.csv.gz";
    Stage(task, name, "shard bytes");
    const json shard = {{"team", "Helios2017"},
                        {"level", "low"},
                        {"sampling", "possession"},
                        {"artifact", name},
                        {"samples", 9}};
    EXPECT_THAT(Complete(task, {{"shards", {shard}}}, {name}).status().message(),
                HasSubstr("/result/shards/0/sampling: sampling possession is not one this task "
                          "extracts"));
  }

  kickoff::testing::TempDir dir_;
  std::unique_ptr<Coordinator> c_;
  int64_t now_ = 1000;
};

TEST_F(CoordinatorTest, ExtractionPerMatchThenTrainingWhenAllExtractionsEnd) {
  auto s = c_->Submit(Body(true), now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const int64_t batch = (*s)["id"];
  json matches = LeaseAll("match");
  ASSERT_EQ(matches.size(), 2u);
  EXPECT_TRUE(LeaseAll("extract").empty());
  CompleteOk(matches[0], {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}});
  // One extract task as soon as that match's result is in.
  json ex = LeaseAll("extract");
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0]["payload"]["match_task"], matches[0]["id"]);
  EXPECT_EQ(ex[0]["payload"]["teams"], json::array({"Helios2017"}));
  EXPECT_EQ(ex[0]["payload"]["log_teams"], json({{"Helios2017", "HELIOS2017"}}));
  EXPECT_THAT(ex[0]["payload"]["log_id"].get<std::string>(), ::testing::StartsWith("b1-m00000-"));
  CompleteOk(matches[1], {{"outcome", "completed"}, {"left_score", 0}, {"right_score", 0}});
  json ex2 = LeaseAll("extract");
  ASSERT_EQ(ex2.size(), 1u);
  CompleteExtract(ex[0], 40);
  EXPECT_TRUE(LeaseAll("train").empty());  // one extraction still runs
  ExpectPossessionShardRefused(ex2[0]);    // this batch extracts pass samples only
  CompleteExtract(ex2[0], 2);
  auto ds = c_->Datasets(std::string("Helios2017"), batch, true);
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  ASSERT_EQ((*ds)["datasets"].size(), 1u);
  EXPECT_EQ((*ds)["datasets"][0]["samples"], 42);
  EXPECT_EQ((*ds)["datasets"][0]["shards"], 2);
  ASSERT_EQ((*ds)["shards"].size(), 2u);
  EXPECT_EQ((*ds)["shards"][0]["task"], ex[0]["id"]);
  auto stored = c_->OpenArtifact(ex[0]["id"].get<int64_t>(), (*ds)["shards"][0]["artifact"]);
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  EXPECT_EQ(rooted::HashFile(stored->fd, nullptr, 0)->sha256, Sha256Hex("shard bytes"));
  EXPECT_EQ((*c_->Datasets(std::string("Cyrus2017"), std::nullopt, false))["datasets"].size(), 0u);
  json train = LeaseAll("train");
  ASSERT_EQ(train.size(), 1u);  // Helios2017 x low
  EXPECT_EQ(train[0]["payload"]["team"], "Helios2017");
  EXPECT_EQ(train[0]["payload"]["level"], "low");
  EXPECT_EQ(train[0]["payload"]["batch"], batch);
  EXPECT_EQ(train[0]["payload"]["max_samples"], 50000);
  auto show = c_->ShowBatch(batch, now_);
  EXPECT_EQ((*show)["state"], "running");
  // A train completion must name its uploaded model and carry top-1/top-2.
  EXPECT_THAT(Complete(train[0]).status().message(),
              HasSubstr("/result/model: a train completion must name its model"));
  json model = {{"artifact", "Helios2017.low.model"},
                {"samples", 42},
                {"metrics", {{"top1", 0.5}, {"top2", 0.75}, {"curve", {{{"epoch", 1}}}}}}};
  EXPECT_THAT(Complete(train[0], {{"model", model}}, {"Helios2017.low.model"}).status().message(),
              HasSubstr("Helios2017.low.model"));  // listed, never uploaded
  json no_top = model;
  no_top["metrics"].erase("top2");
  Stage(train[0], "Helios2017.low.model", "weights");
  EXPECT_THAT(Complete(train[0], {{"model", no_top}}, {"Helios2017.low.model"}).status().message(),
              HasSubstr("/result/model/metrics: missing key \"top2\""));
  // Without top1 (read out of bounds once; issue 19), and with a top1 that is not a number.
  no_top = model;
  no_top["metrics"].erase("top1");
  EXPECT_THAT(Complete(train[0], {{"model", no_top}}, {"Helios2017.low.model"}).status().message(),
              HasSubstr("/result/model/metrics: missing key \"top1\""));
  no_top["metrics"]["top1"] = "high";
  EXPECT_THAT(Complete(train[0], {{"model", no_top}}, {"Helios2017.low.model"}).status().message(),
              HasSubstr("/result/model/metrics/top1: must be a number, not string"));
  CompleteOk(train[0], {{"model", model}}, {"Helios2017.low.model"});
  auto models = c_->Models(std::nullopt, {batch}, false);
  ASSERT_TRUE(models.ok()) << models.status().ToString();
  ASSERT_EQ((*models)["models"].size(), 1u);
  const json& mrow = (*models)["models"][0];
  EXPECT_EQ(mrow["team"], "Helios2017");
  EXPECT_EQ(mrow["level"], "low");
  EXPECT_EQ(mrow["samples"], 42);
  EXPECT_EQ(mrow["artifact"], "Helios2017.low.model");
  EXPECT_EQ(mrow["metrics"]["top1"], 0.5);
  EXPECT_FALSE(mrow["metrics"].contains("curve"));
  EXPECT_TRUE((*c_->Models(std::nullopt, {batch}, true))["models"][0]["metrics"].contains("curve"));
  EXPECT_TRUE((*c_->Models(std::nullopt, {batch + 1}, false))["models"].empty());
  show = c_->ShowBatch(batch, now_);
  EXPECT_EQ((*show)["state"], "finished");
}

TEST_F(CoordinatorTest, FollowUpsLostInACrashAreQueuedAtTheNextStart) {
  auto s = c_->Submit(Body(true), now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  json matches = LeaseAll("match");
  ASSERT_EQ(matches.size(), 2u);
  c_.reset();
  {
    // The completion is committed, and the daemon dies before it queues the
    // extraction: the store alone, as the coordinator's transaction leaves it.
    auto store = db::Store::Open(dir_.File("data/kickoff.db"));
    ASSERT_TRUE(store.ok());
    db::Completion done;
    done.task_id = matches[0]["id"];
    done.attempt_id = matches[0]["attempt_id"];
    done.now = ++now_;
    done.match_result = db::MatchResultRow{};
    done.match_result->left_team = "Helios2017";
    done.match_result->right_team = "Helios2017";
    ASSERT_TRUE((*store)->Complete(done).ok());
  }
  auto reopened = Coordinator::Open(dir_.File("data"), {});
  ASSERT_TRUE(reopened.ok()) << reopened.status().ToString();
  c_ = std::move(reopened).value();
  json ex = LeaseAll("extract");
  ASSERT_EQ(ex.size(), 1u);
  EXPECT_EQ(ex[0]["payload"]["match_task"], matches[0]["id"]);
  // Opening again adds nothing twice.
  c_.reset();
  c_ = std::move(Coordinator::Open(dir_.File("data"), {})).value();
  EXPECT_TRUE(LeaseAll("extract").empty());
}

TEST_F(CoordinatorTest, ExtractCompletionsMustListTheirUploadedShards) {
  ASSERT_TRUE(c_->Submit(Body(true), now_).ok());
  json m = LeaseAll("match")[0];
  CompleteOk(m, {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}});
  json ex = LeaseAll("extract")[0];
  auto r = Complete(ex);
  EXPECT_THAT(r.status().message(),
              HasSubstr("/result/shards: an extract completion must list its shards"));
  auto shard = [](const std::string& team, const std::string& level, const std::string& artifact) {
    return json{
        {"shards", {{{"team", team}, {"level", level}, {"artifact", artifact}, {"samples", 3}}}}};
  };
  r = Complete(ex, shard("Cyrus2017", "low", "a.csv"), {"a.csv"});
  EXPECT_THAT(r.status().message(),
              HasSubstr("/result/shards/0/team: team Cyrus2017 is not one this task extracts"));
  r = Complete(ex, shard("Helios2017", "top", "a.csv"), {"a.csv"});
  EXPECT_THAT(r.status().message(), HasSubstr("/result/shards/0/level: unknown level \"top\""));
  r = Complete(ex, shard("Helios2017", "low", "b.csv"), {"a.csv"});
  EXPECT_THAT(r.status().message(),
              HasSubstr("/result/shards/0/artifact: \"b.csv\" is not an artifact"));
  // Listed but never uploaded: refused, nothing stored.
  r = Complete(ex, shard("Helios2017", "low", "a.csv"), {"a.csv"});
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(),
              HasSubstr("/artifacts/0: \"a.csv\" was not uploaded by this attempt"));
  EXPECT_THAT(r.status().message(), ::testing::Not(HasSubstr(dir_.path())));  // no server paths
  EXPECT_EQ((*c_->Datasets(std::nullopt, std::nullopt, false))["datasets"].size(), 0u);
  // The task is still leased and completes once right.
  Stage(ex, "a.csv", "x");
  CompleteOk(ex, shard("Helios2017", "low", "a.csv"), {"a.csv"});
  EXPECT_EQ((*c_->Datasets(std::nullopt, std::nullopt, false))["datasets"][0]["samples"], 3);
}

TEST_F(CoordinatorTest, NoFollowUpsWithoutExtract) {
  auto s = c_->Submit(Body(false), now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  for (const json& t : LeaseAll("match")) {
    CompleteOk(t, {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 1}});
  }
  EXPECT_TRUE(LeaseAll("extract").empty());
  auto show = c_->ShowBatch((*s)["id"].get<int64_t>(), now_);
  EXPECT_EQ((*show)["state"], "finished");
  EXPECT_EQ((*show)["matches"]["done"], 2);
  EXPECT_THAT(c_->Metrics(), HasSubstr("kickoff_match_results{outcome=\"completed\"} 2"));
}

TEST_F(CoordinatorTest, SubmitErrorsPointIntoTheBody) {
  json b = Body(false);
  b["teams"]["teams"][0]["team_name"] = "HELIOS 2017";
  auto s = c_->Submit(b, now_);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(),
              HasSubstr("/teams/teams/0/team_name: \"HELIOS 2017\" is not a valid"));
  b = Body(false);
  b.erase("server");
  EXPECT_THAT(c_->Submit(b, now_).status().message(), HasSubstr("/: missing key \"server\""));
  b = Body(false);
  b["server"]["options"]["server::port"] = 6000;
  EXPECT_THAT(c_->Submit(b, now_).status().message(),
              HasSubstr("/server/options/server::port: is set by the worker"));
}

TEST_F(CoordinatorTest, ABatchOverTheDaemonsCapIsRefusedWhole) {
  kickoff::testing::TempDir dir;
  CoordinatorOptions options;
  options.max_batch_matches = 10;
  auto c = Coordinator::Open(dir.File("data"), options);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  json b = Body(false);
  b["spec"]["matchups"][0]["rounds"] = 5;  // both sides: 10 matches
  ASSERT_TRUE((*c)->Submit(b, now_).ok());
  b["spec"]["matchups"][0]["rounds"] = 6;
  auto s = (*c)->Submit(b, now_);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(
      s.status().message(),
      HasSubstr("/spec/matchups: the batch has 12 matches; this kickoffd takes at most 10"));
  auto list = (*c)->ListBatches(std::nullopt, 10, 0);
  ASSERT_TRUE(list.ok());
  EXPECT_EQ((*list)["batches"].size(), 1u);  // nothing of the refused one was stored
}

TEST_F(CoordinatorTest, UploadsAreRefusedForStaleAttemptsAndBadNames) {
  ASSERT_TRUE(c_->Submit(Body(false), now_).ok());
  json t = LeaseAll("match")[0];
  const int64_t id = t["id"];
  EXPECT_EQ(c_->staging().BeginUpload(id, "1-1-0000", "game.rcg.gz", 10).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(c_->staging().BeginUpload(id, t["attempt_id"], "../escape", 10).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(c_->staging().BeginUpload(id, t["attempt_id"], "a/b", 10).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(c_->staging().BeginUpload(id, t["attempt_id"], "game.rcg.gz", -1).status().code(),
            StatusCode::kResourceExhausted);
  EXPECT_TRUE(c_->staging().BeginUpload(id, t["attempt_id"], "game.rcg.gz", 10).ok());
}

// Matches after training wait for it, and those whose model was not trained
// are counted as not played, not silently left out of the batch's total.
// (A matchup after training that plays with no model is queued either way.)
TEST_F(CoordinatorTest, MatchesAfterAFailedTrainingAreCountedAsNotPlayed) {
  json body = Body(true);
  body["spec"]["matchups"].push_back(
      {{"left", "Cyrus2018"},
       {"right", "Helios2017"},
       {"rounds", 1},
       {"models", {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "low"}}}}}});
  body["spec"]["limits"]["attempts"] = 1;
  auto s = c_->Submit(body, now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const int64_t batch = (*s)["id"];
  auto show = c_->ShowBatch(batch, now_);
  ASSERT_TRUE(show.ok());
  EXPECT_EQ((*show)["matches"]["total"], 2);
  EXPECT_EQ((*show)["matches"]["planned"], 3);
  EXPECT_EQ((*show)["matches"]["waiting_for_training"], 1);
  EXPECT_EQ((*show)["matches"]["not_played"], 0);
  for (const json& m : LeaseAll("match")) {
    CompleteOk(m, {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}});
  }
  json ex = LeaseAll("extract");
  ASSERT_EQ(ex.size(), 2u);
  CompleteExtract(ex[0], 5);
  CompleteExtract(ex[1], 5);
  json train = LeaseAll("train");
  ASSERT_EQ(train.size(), 1u);
  auto failed = c_->Complete(
      train[0]["id"].get<int64_t>(),
      {{"attempt_id", train[0]["attempt_id"]}, {"success", false}, {"error", "no samples"}},
      ++now_);
  ASSERT_TRUE(failed.ok()) << failed.status().ToString();
  EXPECT_TRUE(LeaseAll("match").empty());  // no model: the match after training is not queued
  show = c_->ShowBatch(batch, now_);
  EXPECT_EQ((*show)["state"], "finished");
  EXPECT_EQ((*show)["matches"]["total"], 2);
  EXPECT_EQ((*show)["matches"]["planned"], 3);
  EXPECT_EQ((*show)["matches"]["waiting_for_training"], 0);
  EXPECT_EQ((*show)["matches"]["not_played"], 1);
  auto list = c_->ListBatches(std::nullopt, 0, 0);
  ASSERT_TRUE(list.ok());
  EXPECT_EQ((*list)["batches"][0]["matches"], 2);
  EXPECT_EQ((*list)["batches"][0]["matches_planned"], 3);
}

// Uploads whose attempt can no longer complete do not stay in the staging
// area until their task completes (which a failed or cancelled one never does).
TEST_F(CoordinatorTest, StagedUploadsOfAttemptsThatCanNoLongerCompleteAreDropped) {
  namespace fs = std::filesystem;
  const std::string staging = dir_.File("data/artifacts/staging");
  auto staged_files = [&] {
    int n = 0;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(staging, ec);
         it != fs::recursive_directory_iterator(); ++it) {
      n += it->is_regular_file() ? 1 : 0;
    }
    return n;
  };
  // An upload cut off: its part, not yet finished.
  auto begin_part = [&](const json& task) {
    auto slot =
        c_->staging().BeginUpload(task["id"].get<int64_t>(), task["attempt_id"], "game.rcg.gz", 10);
    EXPECT_TRUE(slot.ok()) << slot.status().ToString();
    std::ofstream(slot->path, std::ios::binary) << "half";
    return *slot;
  };
  auto s = c_->Submit(Body(false), now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const int64_t batch = (*s)["id"];
  json tasks = LeaseAll("match");
  ASSERT_EQ(tasks.size(), 2u);

  // Given back: the part goes, and the upload still arriving is refused.
  ArtifactStaging::UploadSlot cut = begin_part(tasks[0]);
  EXPECT_EQ(staged_files(), 1);
  ASSERT_TRUE(
      c_->Release(tasks[0]["id"], json{{"attempt_id", tasks[0]["attempt_id"]}}, ++now_).ok());
  EXPECT_EQ(staged_files(), 0);
  auto d = Sha256File(cut.path);
  EXPECT_FALSE(d.ok());
  EXPECT_FALSE(c_->staging().OwnsUpload(cut));

  // Expired: a finished upload and a part of the same attempt go.
  Stage(tasks[1], "game.rcl.gz", "text log");
  begin_part(tasks[1]);
  EXPECT_EQ(staged_files(), 2);
  auto reaped = c_->ReapExpired(now_ + 24 * 3600 * 1000LL);
  ASSERT_TRUE(reaped.ok());
  EXPECT_EQ(*reaped, 1);
  EXPECT_EQ(staged_files(), 0);

  // The live attempt's part survives a restart; a stray one of an earlier
  // attempt, and one of a task the database does not have, do not; a
  // directory that is no task's is not kickoffd's to remove.
  now_ += 24 * 3600 * 1000LL;
  json again = LeaseAll("match");
  ASSERT_EQ(again.size(), 2u);
  begin_part(again[0]);
  const std::string earlier =
      staging + "/" + std::to_string(again[0]["id"].get<int64_t>()) + "/1-old";
  fs::create_directories(earlier);
  std::ofstream(earlier + "/game.rcg.gz.part") << "old";
  fs::create_directories(staging + "/999999/9-x");
  std::ofstream(staging + "/999999/9-x/game.rcg.gz.part") << "orphan";
  fs::create_directories(staging + "/notes");
  std::ofstream(staging + "/notes/keep.txt") << "someone's";
  EXPECT_EQ(staged_files(), 4);
  c_.reset();
  c_ = std::move(Coordinator::Open(dir_.File("data"), {})).value();
  EXPECT_EQ(staged_files(), 2);
  EXPECT_TRUE(fs::exists(staging + "/notes/keep.txt"));
  EXPECT_FALSE(fs::exists(earlier));
  EXPECT_FALSE(fs::exists(staging + "/999999"));

  // Cancelled: the live part goes too.
  ASSERT_TRUE(c_->Cancel(batch, ++now_).ok());
  EXPECT_EQ(staged_files(), 1);  // the notes
  EXPECT_THAT(c_->Metrics(), HasSubstr("kickoff_staged_attempts_dropped_total 3\n"));
}

// The worker never saw the answer (kickoffd or the connection went away after
// the commit) and sends the completion again: the same answer, nothing
// stored twice; another attempt's late completion is still stale.
TEST_F(CoordinatorTest, ACompletionRepeatedAfterItsCommitGetsTheSameAnswer) {
  auto s = c_->Submit(Body(false), now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  json tasks = LeaseAll("match");
  ASSERT_EQ(tasks.size(), 2u);
  const json result = {{"outcome", "completed"}, {"left_score", 2}, {"right_score", 1}};
  Stage(tasks[0], "game.rcg.gz", "a game");
  auto first = Complete(tasks[0], result, {"game.rcg.gz"});
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  auto again = Complete(tasks[0], result, {"game.rcg.gz"});  // its upload is no longer staged
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(*again, *first);
  auto arts = c_->store().ListArtifacts(tasks[0]["id"].get<int64_t>());
  ASSERT_TRUE(arts.ok());
  EXPECT_EQ(arts->size(), 1u);
  // A failed completion that requeued the task: repeated, still "queued",
  // even once another attempt holds the task.
  auto failed = c_->Complete(tasks[1]["id"].get<int64_t>(),
                             json{{"attempt_id", tasks[1]["attempt_id"]},
                                  {"success", false},
                                  {"error", "the server did not start"}},
                             ++now_);
  ASSERT_TRUE(failed.ok()) << failed.status().ToString();
  EXPECT_EQ((*failed)["state"], "queued");
  json next = LeaseAll("match");
  ASSERT_EQ(next.size(), 1u);
  auto repeated = c_->Complete(tasks[1]["id"].get<int64_t>(),
                               json{{"attempt_id", tasks[1]["attempt_id"]},
                                    {"success", false},
                                    {"error", "the server did not start"}},
                               ++now_);
  ASSERT_TRUE(repeated.ok()) << repeated.status().ToString();
  EXPECT_EQ(*repeated, *failed);
  json stale = next[0];
  stale["attempt_id"] = "2-9-0000000000000000";
  EXPECT_THAT(Complete(stale, result).status().message(), HasSubstr("stale attempt"));
}

// The move after the commit fails (an I/O error there): the rows stand, the
// upload stays staged, and the next start moves it into place.
TEST_F(CoordinatorTest, AMoveThatFailsAfterTheCommitIsFinishedAtTheNextStart) {
  if (!failpoint::Armable()) {
    GTEST_SKIP() << "failpoints are not armable in this build (-DKICKOFF_FAILPOINTS=OFF)";
  }
  auto s = c_->Submit(Body(false), now_);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  json tasks = LeaseAll("match");
  Stage(tasks[0], "game.rcg.gz", "a game");
  Stage(tasks[0], "game.rcl.gz", "its text");
  ASSERT_TRUE(failpoint::Arm("kickoffd.complete.adopted", {failpoint::Action::kError, 1, 0}).ok());
  const json result = {{"outcome", "completed"}, {"left_score", 0}, {"right_score", 0}};
  auto r = Complete(tasks[0], result, {"game.rcg.gz", "game.rcl.gz"});
  failpoint::DisarmAll();
  ASSERT_TRUE(r.ok()) << r.status().ToString();  // committed: the answer stands
  const int64_t id = tasks[0]["id"].get<int64_t>();
  const std::string stored = dir_.File("data/artifacts/" + std::to_string(id));
  EXPECT_FALSE(std::filesystem::exists(stored + "/game.rcl.gz"));
  EXPECT_FALSE(c_->OpenArtifact(id, "game.rcl.gz").ok());
  c_.reset();
  c_ = std::move(Coordinator::Open(dir_.File("data"), {})).value();
  EXPECT_EQ(kickoff::testing::ReadFile(stored + "/game.rcg.gz"), "a game");
  EXPECT_EQ(kickoff::testing::ReadFile(stored + "/game.rcl.gz"), "its text");
  EXPECT_TRUE(c_->OpenArtifact(id, "game.rcl.gz").ok());
  EXPECT_FALSE(std::filesystem::exists(dir_.File("data/artifacts/staging/" + std::to_string(id))));
}

}  // namespace
}  // namespace kickoff::orchestrator
