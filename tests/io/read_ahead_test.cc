// ReadAhead: the source's chunks, info and error as the source gave them, read on another thread
// at most a few chunks ahead, and stopped cleanly when its consumer leaves early.
#include "core/io/read_ahead.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <string>
#include <thread>

namespace pcm {
namespace {

// Chunks 0, 1, ... of `points` points each, chunk i's positions all (i, i, i); its origin is
// set on the first chunk, as file readers do; optionally an error instead of chunk `fail_at`.
class CountingSource final : public PointSource {
 public:
  CountingSource(size_t chunks, size_t points, std::optional<size_t> fail_at = std::nullopt)
      : chunks_(chunks), points_(points), fail_at_(fail_at) {
    info_.format = "test";
    info_.point_count = chunks * points;
  }
  const CloudInfo& info() const override { return info_; }
  Result<PointBatch> Next() override {
    const size_t i = read_++;
    if (fail_at_ && i == *fail_at_) return DataLossError("chunk " + std::to_string(i) + " is bad");
    PointBatch chunk;
    if (i >= chunks_) return chunk;
    info_.origin = Vec3d(1, 2, 3);
    for (size_t p = 0; p < points_; ++p) chunk.Append(Vec3f::Constant(float(i)));
    return chunk;
  }
  size_t read() const { return read_.load(); }

 private:
  CloudInfo info_;
  size_t chunks_, points_;
  std::optional<size_t> fail_at_;
  std::atomic<size_t> read_{0};
};

TEST(ReadAheadTest, DeliversTheSourcesChunksInOrderThenItsEnd) {
  CountingSource source(50, 100);
  ReadAhead ahead(source, 2);
  EXPECT_EQ(ahead.info().point_count, 5000u);
  EXPECT_EQ(ahead.info().origin, Vec3d::Zero());  // before the first chunk
  for (size_t i = 0; i < 50; ++i) {
    auto chunk = ahead.Next();
    ASSERT_TRUE(chunk.ok());
    ASSERT_EQ(chunk->size(), 100u) << "chunk " << i;
    EXPECT_EQ(chunk->positions()[0], Vec3f::Constant(float(i)));
    EXPECT_EQ(ahead.info().origin, Vec3d(1, 2, 3));
  }
  for (int end = 0; end < 2; ++end) {
    auto chunk = ahead.Next();
    ASSERT_TRUE(chunk.ok());
    EXPECT_TRUE(chunk->empty());
  }
  EXPECT_EQ(source.read(), 51u);  // the 50 chunks and the end, nothing past it
}

TEST(ReadAheadTest, PassesTheSourcesErrorOnThenEnds) {
  CountingSource source(10, 10, 4);
  ReadAhead ahead(source);
  for (size_t i = 0; i < 4; ++i) ASSERT_TRUE(ahead.Next().ok());
  const auto failed = ahead.Next();
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().code(), StatusCode::kDataLoss);
  EXPECT_EQ(failed.status().message(), "chunk 4 is bad");
  const auto after = ahead.Next();
  ASSERT_TRUE(after.ok());
  EXPECT_TRUE(after->empty());
  EXPECT_EQ(source.read(), 5u);  // nothing read after the error
}

TEST(ReadAheadTest, ReadsAtMostDepthChunksAheadAndStopsWhenLeftEarly) {
  CountingSource source(1000, 10);
  {
    ReadAhead ahead(source, 3);
    ASSERT_TRUE(ahead.Next().ok());
    // The reader fills its 3 places and reads one more, which it holds until a place frees.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (source.read() < 5 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    std::this_thread::sleep_for(
        std::chrono::milliseconds(50));  // time to read too far, if it would
    EXPECT_EQ(source.read(), 5u);
  }  // destroyed with chunks ahead: the reader stops and is joined
  EXPECT_EQ(source.read(), 5u);
}

}  // namespace
}  // namespace pcm
