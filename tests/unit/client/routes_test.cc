#include "client/routes.h"

#include <gtest/gtest.h>

namespace kickoff::client::routes {
namespace {

TEST(RoutesTest, BatchRoutesEncodeWhatTheUserWrote) {
  EXPECT_EQ(Batches(), "/v1/batches");
  EXPECT_EQ(BatchList(0, std::nullopt), "/v1/batches?last=0");
  EXPECT_EQ(BatchList(5, std::string("night ly&x")), "/v1/batches?last=5&label=night%20ly%26x");
  EXPECT_EQ(Batch("12"), "/v1/batches/12");
  EXPECT_EQ(Batch("1/../2"), "/v1/batches/1%2F..%2F2");
  EXPECT_EQ(BatchAction("3", "cancel"), "/v1/batches/3/cancel");
  EXPECT_EQ(BatchResults("3"), "/v1/batches/3/results");
}

TEST(RoutesTest, QueriesCarryOnlyWhatIsGiven) {
  EXPECT_EQ(Datasets({}), "/v1/datasets");
  EXPECT_EQ(Datasets({std::string("Helios2017"), std::string("4"), true}),
            "/v1/datasets?team=Helios2017&batch=4&shards=1");
  EXPECT_EQ(Models({}), "/v1/models");
  EXPECT_EQ(Models({std::string("A b"), {"1", "2"}, true}),
            "/v1/models?batch=1%2C2&team=A%20b&curves=1");
}

TEST(RoutesTest, TaskRoutesAndUploads) {
  EXPECT_EQ(Lease(), "/v1/lease");
  EXPECT_EQ(TaskAction(7, "heartbeat"), "/v1/tasks/7/heartbeat");
  EXPECT_EQ(UploadState(7, "game.rcg.gz", "a+b"),
            "/v1/tasks/7/uploads/game.rcg.gz?attempt_id=a%2Bb");
  EXPECT_EQ(Artifact(7, "game.rcg.gz"), "/v1/tasks/7/artifacts/game.rcg.gz");
  EXPECT_EQ(ArtifactUpload({7, "x.gz", "a", 10, std::string("ff")}),
            "/v1/tasks/7/artifacts/x.gz?attempt_id=a&size=10&sha256=ff");
  ArtifactPut resumed{7, "x.gz", "a", 10, std::string("ff"), 4};
  EXPECT_EQ(ArtifactUpload(resumed),
            "/v1/tasks/7/artifacts/x.gz?attempt_id=a&size=10&sha256=ff&offset=4");
  ArtifactPut part{7, "x.gz", "a"};
  part.partial = true;
  EXPECT_EQ(ArtifactUpload(part), "/v1/tasks/7/artifacts/x.gz?attempt_id=a&offset=0&partial=1");
}

}  // namespace
}  // namespace kickoff::client::routes
