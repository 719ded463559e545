#include "core/base/status.h"

#include <gtest/gtest.h>

namespace pcm {
namespace {

Result<int> ParsePositive(int v) {
  if (v <= 0) return InvalidArgumentError("value " + std::to_string(v) + " is not positive");
  return v;
}

Result<int> Doubled(int v) {
  PCM_ASSIGN_OR_RETURN(int x, ParsePositive(v));
  return 2 * x;
}

TEST(StatusTest, CodesMatchGrpcNumbering) {
  EXPECT_EQ(static_cast<int>(StatusCode::kInvalidArgument), 3);
  EXPECT_EQ(static_cast<int>(StatusCode::kResourceExhausted), 8);
  EXPECT_EQ(static_cast<int>(StatusCode::kDataLoss), 15);
  EXPECT_EQ(InvalidArgumentError("x").ToString(), "INVALID_ARGUMENT: x");
  EXPECT_EQ(Status::Ok().ToString(), "OK");
}

TEST(StatusTest, ResultCarriesValueOrError) {
  Result<int> good = Doubled(4);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 8);
  Result<int> bad = Doubled(-1);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "value -1 is not positive");
  EXPECT_EQ(bad.status().WithContext("file a.ply").message(),
            "file a.ply: value -1 is not positive");
}

// A context the message already starts with (a reader's "path:line:" or "path: byte N:") is not
// added again: "x.ply: x.ply: byte 4927: truncated" named the file twice.
TEST(StatusTest, WithContextNamesAFileOnce) {
  const Status read = InvalidArgumentError("x.ply: byte 4927: truncated");
  EXPECT_EQ(read.WithContext("x.ply").message(), "x.ply: byte 4927: truncated");
  EXPECT_EQ(InvalidArgumentError("x.ply:9: bad").WithContext("x.ply").message(), "x.ply:9: bad");
  EXPECT_EQ(read.WithContext("y.ply").message(), "y.ply: x.ply: byte 4927: truncated");
  EXPECT_EQ(read.WithContext("x.pl").message(), "x.pl: x.ply: byte 4927: truncated");
  EXPECT_EQ(read.WithContext("x.ply").code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Status::Ok().WithContext("x.ply").ok());
}

}  // namespace
}  // namespace pcm
