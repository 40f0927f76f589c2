#include "orchestrator/artifact_staging.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// The staging area of a data directory whose queue is a map: task -> the
// attempt it is leased under ("" not leased; absent: no such task; "?" the
// queue cannot say).
class ArtifactStagingTest : public ::testing::Test {
 protected:
  ArtifactStagingTest()
      : staging_(DataDir(dir_.path()), 1000,
                 [this](int64_t task) -> Result<std::optional<std::string>> {
                   auto it = leased_.find(task);
                   if (it == leased_.end()) {
                     return Status::NotFound("no task " + std::to_string(task));
                   }
                   if (it->second == "?") {
                     return Status::Unavailable("the database is busy");
                   }
                   return it->second.empty() ? std::nullopt : std::optional(it->second);
                 }) {
    leased_ = {{1, "1-1-a"}, {2, "2-1-b"}};
  }

  // Uploads content whole as task's artifact name; the digest it declares.
  Status Upload(int64_t task, const std::string& attempt, const std::string& name,
                const std::string& content, std::string declared_sha = "") {
    const FileDigest d = Sha256Of(content);
    auto slot = staging_.BeginUpload(task, attempt, name, d.size);
    if (!slot.ok()) {
      return slot.status();
    }
    std::ofstream(slot->path, std::ios::binary) << content;
    return staging_.FinishUpload(*slot, d, d.size, declared_sha.empty() ? d.sha256 : declared_sha);
  }
  static FileDigest Sha256Of(const std::string& content) {
    Sha256 h;
    h.Update(content);
    FileDigest d;
    d.sha256 = h.HexDigest();
    d.size = static_cast<int64_t>(content.size());
    return d;
  }

  kickoff::testing::TempDir dir_;
  std::map<int64_t, std::string> leased_;
  ArtifactStaging staging_;
};

TEST_F(ArtifactStagingTest, OnlyALiveAttemptUploadsAndOnlyUnderSafeNamesAndSizes) {
  EXPECT_EQ(staging_.BeginUpload(1, "1-1-old", "game.rcg.gz", 10).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(staging_.BeginUpload(9, "9-1-a", "game.rcg.gz", 10).status().code(),
            StatusCode::kNotFound);
  EXPECT_EQ(staging_.BeginUpload(1, "1-1-a", "../x", 10).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(staging_.BeginUpload(1, "../a", "x", 10).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(staging_.BeginUpload(1, "1-1-a", "x", 1001).status().code(),
            StatusCode::kResourceExhausted);
  EXPECT_EQ(staging_.BeginUpload(1, "1-1-a", "x", 10, 11).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_TRUE(staging_.BeginUpload(1, "1-1-a", "x", 10).ok());
}

TEST_F(ArtifactStagingTest, AnUploadIsKeptOnlyWhenItMatchesWhatWasDeclared) {
  Status bad = Upload(1, "1-1-a", "game.rcg.gz", "abc", std::string(64, '0'));
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.message(), HasSubstr("upload does not match"));
  EXPECT_FALSE(staging_.UploadState(1, "1-1-a", "game.rcg.gz")->complete);
  ASSERT_TRUE(Upload(1, "1-1-a", "game.rcg.gz", "abc").ok());
  Result<msg::UploadState> st = staging_.UploadState(1, "1-1-a", "game.rcg.gz");
  ASSERT_TRUE(st.ok());
  EXPECT_TRUE(st->complete);
  EXPECT_EQ(st->received, 3);
  EXPECT_EQ(st->sha256, Sha256Of("abc").sha256);
}

TEST_F(ArtifactStagingTest, ACutUploadResumesWhereItStoppedAndTheNewestUploadOwnsTheFile) {
  const FileDigest whole = Sha256Of("abcdef");
  auto first = staging_.BeginUpload(1, "1-1-a", "log", whole.size);
  ASSERT_TRUE(first.ok());
  std::ofstream(first->path, std::ios::binary) << "abc";
  staging_.AbandonUpload(*first, true);  // the connection went away
  EXPECT_EQ(staging_.UploadState(1, "1-1-a", "log")->received, 3);
  EXPECT_EQ(staging_.BeginUpload(1, "1-1-a", "log", whole.size, 4).status().code(),
            StatusCode::kFailedPrecondition);  // more than arrived
  auto older = staging_.BeginUpload(1, "1-1-a", "log", whole.size, 3);
  auto newer = staging_.BeginUpload(1, "1-1-a", "log", whole.size, 3);
  ASSERT_TRUE(older.ok() && newer.ok());
  EXPECT_FALSE(staging_.OwnsUpload(*older));
  EXPECT_EQ(staging_.FinishUpload(*older, whole, whole.size, whole.sha256).code(),
            StatusCode::kFailedPrecondition);
  std::ofstream(newer->path, std::ios::binary | std::ios::app) << "def";
  ASSERT_TRUE(staging_.FinishUpload(*newer, whole, whole.size, whole.sha256).ok());
  EXPECT_EQ(staging_.counters().uploads_resumed, 1);
  EXPECT_EQ(staging_.counters().bytes_resumed, 3);
}

TEST_F(ArtifactStagingTest, APartKeepsItsHashForTheUploadThatEndsTheFile) {
  auto part = staging_.BeginPartialUpload(1, "1-1-a", "game.rcg.gz", 0, 4);
  ASSERT_TRUE(part.ok());
  std::ofstream(part->path, std::ios::binary) << "abcd";
  auto hash = std::make_shared<Sha256>();
  hash->Update("abcd");
  ASSERT_TRUE(staging_.EndPartialUpload(*part, hash, 4).ok());
  EXPECT_EQ(staging_.counters().parts_received, 1);
  EXPECT_EQ(staging_.counters().bytes_in_parts, 4);
  auto end = staging_.BeginUpload(1, "1-1-a", "game.rcg.gz", 6, 4);
  ASSERT_TRUE(end.ok());
  EXPECT_EQ(end->prefix, hash);  // the final upload hashes only its own bytes
  // A kept hash serves only the upload that starts where it ends.
  ASSERT_TRUE(
      staging_
          .EndPartialUpload(*staging_.BeginPartialUpload(1, "1-1-a", "game.rcg.gz", 4, 0), hash, 4)
          .ok());
  EXPECT_EQ(staging_.BeginUpload(1, "1-1-a", "game.rcg.gz", 6, 2)->prefix, nullptr);
}

TEST_F(ArtifactStagingTest, ACompletionAdoptsItsUploadsOnlyWhenEveryOneArrived) {
  ASSERT_TRUE(Upload(1, "1-1-a", "game.rcg.gz", "game").ok());
  Result<std::vector<db::ArtifactRow>> missing =
      staging_.Ready(1, "1-1-a", {"game.rcg.gz", "text.rcl.gz"}, 500);
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(missing.status().message(),
              HasSubstr("/artifacts/1: \"text.rcl.gz\" was not uploaded"));
  ASSERT_TRUE(Upload(1, "1-1-a", "text.rcl.gz", "text").ok());
  Result<std::vector<db::ArtifactRow>> rows =
      staging_.Ready(1, "1-1-a", {"game.rcg.gz", "text.rcl.gz"}, 500);
  ASSERT_TRUE(rows.ok()) << rows.status().ToString();
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_EQ(rows->at(0).path, "artifacts/1/game.rcg.gz");
  EXPECT_EQ(rows->at(0).sha256, Sha256Of("game").sha256);
  EXPECT_EQ(rows->at(1).size, 4);
  EXPECT_EQ(rows->at(1).created_at, 500);
  // Ready moves nothing: the rows are committed first, then Adopt moves.
  EXPECT_TRUE(fs::exists(dir_.File("artifacts/staging/1/1-1-a/game.rcg.gz")));
  EXPECT_FALSE(fs::exists(dir_.File("artifacts/1")));
  ASSERT_TRUE(staging_.Adopt(1, "1-1-a", {"game.rcg.gz", "text.rcl.gz"}).ok());
  EXPECT_TRUE(fs::exists(dir_.File("artifacts/1/text.rcl.gz")));
  EXPECT_FALSE(fs::exists(dir_.File("artifacts/staging/1/1-1-a/text.rcl.gz")));
  // Again (a start after a crash that came after the moves): nothing to do.
  EXPECT_TRUE(staging_.Adopt(1, "1-1-a", {"game.rcg.gz", "text.rcl.gz"}).ok());
  staging_.Clear(1);
  EXPECT_FALSE(fs::exists(dir_.File("artifacts/staging/1")));
}

TEST_F(ArtifactStagingTest, StartUpFinishesTheMovesOfStoredCompletionsOnly) {
  ASSERT_TRUE(Upload(1, "1-1-a", "game.rcg.gz", "game").ok());
  ASSERT_TRUE(Upload(1, "1-1-a", "text.rcl.gz", "text").ok());
  ASSERT_TRUE(Upload(2, "2-1-b", "game.rcg.gz", "other").ok());
  // Task 1's completion was committed and one of its two files moved before
  // a crash; task 2's was not committed.
  ASSERT_TRUE(staging_.Adopt(1, "1-1-a", {"game.rcg.gz"}).ok());
  ArtifactStaging after(DataDir(dir_.path()), 1 << 20,
                        [](int64_t) { return Result<std::optional<std::string>>(std::nullopt); });
  std::vector<std::pair<int64_t, std::string>> asked;
  const int64_t moved = after.RollForward(
      [&](int64_t task, const std::string& attempt) -> std::optional<std::vector<std::string>> {
        asked.emplace_back(task, attempt);
        if (task == 1 && attempt == "1-1-a") {
          return std::vector<std::string>{"game.rcg.gz", "text.rcl.gz"};
        }
        return std::nullopt;
      });
  EXPECT_EQ(moved, 1);
  EXPECT_EQ(asked.size(), 2u);
  EXPECT_EQ(kickoff::testing::ReadFile(dir_.File("artifacts/1/text.rcl.gz")), "text");
  EXPECT_EQ(kickoff::testing::ReadFile(dir_.File("artifacts/1/game.rcg.gz")), "game");
  EXPECT_FALSE(fs::exists(dir_.File("artifacts/2")));
  EXPECT_TRUE(fs::exists(dir_.File("artifacts/staging/2/2-1-b/game.rcg.gz")));
}

TEST_F(ArtifactStagingTest, StaleAttemptsAreDroppedAndWhatTheQueueCannotJudgeIsKept) {
  ASSERT_TRUE(Upload(1, "1-1-a", "x", "1").ok());
  ASSERT_TRUE(Upload(2, "2-1-b", "x", "2").ok());
  leased_[1] = "1-2-c";  // a new attempt: the first one can no longer complete
  ASSERT_TRUE(Upload(1, "1-2-c", "x", "3").ok());
  fs::create_directories(dir_.File("artifacts/staging/3/3-1-d"));  // a task that is gone
  fs::create_directories(dir_.File("artifacts/staging/notes"));    // not a task's
  leased_[2] = "?";
  EXPECT_EQ(staging_.DropStale(std::nullopt), 2);
  EXPECT_FALSE(fs::exists(dir_.File("artifacts/staging/1/1-1-a")));
  EXPECT_TRUE(fs::exists(dir_.File("artifacts/staging/1/1-2-c/x")));
  EXPECT_TRUE(fs::exists(dir_.File("artifacts/staging/2/2-1-b/x")));
  EXPECT_FALSE(fs::exists(dir_.File("artifacts/staging/3")));
  EXPECT_TRUE(fs::exists(dir_.File("artifacts/staging/notes")));
  leased_[2] = "";  // given back
  EXPECT_EQ(staging_.DropStale(2), 1);
  EXPECT_EQ(staging_.counters().attempts_dropped, 3);
}

}  // namespace
}  // namespace kickoff::orchestrator
