#include "core/status.h"

#include <gtest/gtest.h>

namespace kickoff {
namespace {

Result<int> Half(int x) {
  if (x % 2 != 0) {
    return Status::InvalidArgument(std::to_string(x) + " is odd");
  }
  return x / 2;
}

Result<int> Quarter(int x) {
  KICKOFF_ASSIGN_OR_RETURN(int h, Half(x));
  return Half(h);
}

TEST(StatusTest, OkAndErrors) {
  EXPECT_TRUE(Status::Ok().ok());
  Status s = Status::NotFound("no batch 3");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.ToString(), "not found: no batch 3");
  EXPECT_EQ(s.WithPrefix("GET /v1/batches/3").message(), "GET /v1/batches/3: no batch 3");
}

TEST(StatusTest, ResultPropagates) {
  EXPECT_EQ(*Quarter(8), 2);
  Result<int> r = Quarter(6);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "3 is odd");
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace kickoff
