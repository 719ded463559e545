#include "core/codec/block_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

#include "core/codec/pcmz_stream.h"
#include "tests/codec/codec_test_util.h"
#include "tests/support/models.h"

namespace pcm::codec {
namespace {

TEST(BlockCodecTest, RoundTripsSampledModelsOnTheGrid) {
  for (const char* model : {"bunny.off", "fandisk.off"}) {
    SCOPED_TRACE(model);
    PointBatch points = Tagged(testing::SampleModel(model, 20000, 3).samples.points.Clone(), 4);
    const BlockFormat format = FormatFor(points, {.normals = true, .features = true});
    PointBatch promised;
    auto payload = EncodeBlock(points, format, &promised);
    ASSERT_TRUE(payload.ok()) << payload.status().ToString();
    auto decoded = DecodeBlock(*payload, static_cast<uint32_t>(points.size()), format);
    ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
    ExpectRoundTrip(points, *decoded, format);
    EXPECT_EQ(Sorted(*decoded), Sorted(promised));
    std::printf("%s: %zu points, %.2f bits a point\n", model, points.size(),
                8.0 * payload->size() / points.size());
  }
}

}  // namespace
}  // namespace pcm::codec
