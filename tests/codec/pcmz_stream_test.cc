#include "core/codec/pcmz_stream.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <random>

#include "core/codec/crc32c.h"
#include "tests/codec/codec_test_util.h"
#include "tests/support/models.h"

namespace pcm::codec {
namespace {

class MemoryBytes final : public ByteSource {
 public:
  explicit MemoryBytes(std::vector<uint8_t> bytes) : bytes_(std::move(bytes)) {}
  Result<size_t> Read(std::span<uint8_t> out) override {
    const size_t n = std::min(out.size(), bytes_.size() - at_);
    if (n > 0) std::memcpy(out.data(), bytes_.data() + at_, n);  // an empty vector's data() is null
    at_ += n;
    return n;
  }

 private:
  std::vector<uint8_t> bytes_;
  size_t at_ = 0;
};

// Codes `points`, `chunk` points an Add.
std::vector<uint8_t> Encode(const PointBatch& points, const PcmzEncodeOptions& options,
                            size_t chunk = 10000) {
  std::vector<uint8_t> out;
  PcmzEncoder encoder(options, [&](std::vector<uint8_t> bytes) {
    out.insert(out.end(), bytes.begin(), bytes.end());
    return Status::Ok();
  });
  for (size_t start = 0; start < points.size(); start += chunk) {
    PointBatch part(points.attributes());
    for (size_t i = start; i < std::min(points.size(), start + chunk); ++i) {
      part.AppendFrom(points, i);
    }
    EXPECT_TRUE(encoder.Add(part).ok());
  }
  EXPECT_TRUE(encoder.Finish().ok());
  return out;
}

struct Decoded {
  PcmzHeader header;
  PointBatch points;
  uint64_t blocks = 0;
};

Result<Decoded> Decode(std::vector<uint8_t> bytes) {
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<PcmzReader> reader,
                       PcmzReader::Open(std::make_unique<MemoryBytes>(std::move(bytes))));
  Decoded out{reader->header(), PointBatch(reader->header().format.planes)};
  for (;;) {
    PCM_ASSIGN_OR_RETURN(PointBatch block, reader->Next());
    if (block.empty()) break;
    out.points.AppendAll(block);
  }
  out.blocks = reader->blocks();
  return out;
}

PcmzEncodeOptions OptionsFor(Attributes planes, uint32_t block_points = 4096) {
  PcmzEncodeOptions options;
  options.planes = planes;
  options.block_points = block_points;
  options.comments = {"pcm original_points 123456", "made by a test"};
  options.original_points = 123456;
  return options;
}

PointBatch Fandisk(size_t n) {
  return Tagged(testing::SampleModel("fandisk.off", n, 5).samples.points.Clone(), 9);
}

TEST(PcmzStreamTest, RoundTripsAModelInBlocksWithItsHeader) {
  const PointBatch points = Fandisk(30000);
  const PcmzEncodeOptions options = OptionsFor({.normals = true, .features = true});
  auto decoded = Decode(Encode(points, options));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->blocks, 8u);  // 30000 points, 4096 a block
  EXPECT_EQ(decoded->header.comments, options.comments);
  EXPECT_EQ(decoded->header.original_points, 123456u);
  EXPECT_EQ(decoded->header.format.step, DerivedStep(points.positions().first(4096)));
  // Blocks are sorted on their own: compare block by block.
  for (size_t b = 0; b < 8; ++b) {
    const size_t first = b * 4096, count = std::min<size_t>(4096, points.size() - first);
    PointBatch in(points.attributes()), out(points.attributes());
    for (size_t i = first; i < first + count; ++i) {
      in.AppendFrom(points, i);
      out.AppendFrom(decoded->points, i);
    }
    ExpectRoundTrip(in, out, decoded->header.format);
  }
}

TEST(PcmzStreamTest, TheBytesDoNotDependOnHowPointsArrive) {
  const PointBatch points = Fandisk(20000);
  const PcmzEncodeOptions options = OptionsFor({.normals = true, .features = true});
  const std::vector<uint8_t> whole = Encode(points, options, points.size());
  EXPECT_EQ(Encode(points, options, 1), whole);
  EXPECT_EQ(Encode(points, options, 777), whole);
}

TEST(PcmzStreamTest, TheBytesAndPointsDoNotDependOnThreads) {
  const PointBatch points = Fandisk(40000);
  const PcmzEncodeOptions options = OptionsFor({.normals = true, .features = true}, 3000);
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<uint8_t> bytes = Encode(points, options);
    auto decoded = Decode(bytes);
    EXPECT_TRUE(decoded.ok());
    return std::make_pair(bytes, Sorted(decoded->points));
  };
  const auto one = run(1);
  const auto two = run(2);
  EXPECT_EQ(one.first, two.first);
  EXPECT_EQ(one.second, two.second);
}

// A cloud of `n` points from `make(i)`, positions only, coded at `step`, decoded.
template <typename Make>
void ExpectDegenerateRoundTrip(const char* what, size_t n, double step, Make make,
                               uint64_t expected_blocks = 0) {
  SCOPED_TRACE(what);
  PointBatch points(Attributes{});
  for (size_t i = 0; i < n; ++i) points.Append(make(i));
  PcmzEncodeOptions options = OptionsFor({}, 1000);
  options.step = step;
  auto decoded = Decode(Encode(points, options));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  ASSERT_EQ(decoded->points.size(), n);
  if (expected_blocks != 0) {
    EXPECT_EQ(decoded->blocks, expected_blocks);
  }
  std::vector<Key> want = Sorted(Quantized(points, step)), got = Sorted(decoded->points);
  EXPECT_EQ(got, want);
}

TEST(PcmzStreamTest, RoundTripsDegenerateClouds) {
  ExpectDegenerateRoundTrip("one point", 1, 0.01, [](size_t) { return Vec3f(1, 2, 3); });
  ExpectDegenerateRoundTrip("all points equal", 2500, 0.01,
                            [](size_t) { return Vec3f(-4, 0.5f, 7); });
  ExpectDegenerateRoundTrip("a line", 3000, 0.001,
                            [](size_t i) { return Vec3f(0.01f * i, 0.01f * i, 3); });
  ExpectDegenerateRoundTrip("a plane", 3000, 0.001, [](size_t i) {
    return Vec3f(0.013f * (i % 61), 0.017f * (i / 61), -1);
  });
  // Two points 2^21 - 1 cells apart fit one block; 2^21 apart, they take two.
  ExpectDegenerateRoundTrip(
      "the widest block", 2, 1.0,
      [](size_t i) { return Vec3f(i ? 2097151.0f - 1000000 : -1000000, 0, 0); }, 1);
  ExpectDegenerateRoundTrip(
      "wider than a block", 2, 1.0, [](size_t i) { return Vec3f(i ? 1097152.0f : -1000000, 0, 0); },
      2);
  ExpectDegenerateRoundTrip("grid extremes", 4, 1.0 / 1024, [](size_t i) {
    return Vec3f(i & 1 ? 4095.999f : -4095.999f, i & 2 ? 2047.5f : -2047.5f, 0);
  });
}

TEST(PcmzStreamTest, KeepsAGeoreferencedOriginAndItsOffsets) {
  PointBatch points(Attributes{});
  for (int i = 0; i < 500; ++i) points.Append(Vec3f(0.25f * (i % 25), 0.5f * (i / 25), 12.125f));
  PcmzEncodeOptions options = OptionsFor({});
  options.origin = Vec3d(637012, 849321, 112);
  options.step = 0.01;
  auto decoded = Decode(Encode(points, options));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->header.origin, options.origin);
  EXPECT_EQ(Sorted(decoded->points), Sorted(Quantized(points, 0.01)));
}

// A small stream of two blocks: every field of every frame within a few hundred bytes.
std::vector<uint8_t> SmallStream() {
  const PointBatch points = Fandisk(300);
  return Encode(points, OptionsFor({.normals = true, .features = true}, 150));
}

TEST(PcmzStreamTest, EveryTruncationIsAnErrorNamingWhere) {
  const std::vector<uint8_t> bytes = SmallStream();
  ASSERT_TRUE(Decode(bytes).ok());
  for (size_t size = 0; size < bytes.size(); ++size) {
    auto decoded = Decode(std::vector<uint8_t>(bytes.begin(), bytes.begin() + size));
    ASSERT_FALSE(decoded.ok()) << "cut at " << size << " of " << bytes.size();
    EXPECT_NE(decoded.status().message().find("byte "), std::string::npos)
        << decoded.status().ToString();
  }
}

TEST(PcmzStreamTest, EveryByteFlipIsCaught) {
  const std::vector<uint8_t> bytes = SmallStream();
  std::mt19937_64 random(2024);
  for (int trial = 0; trial < 4000; ++trial) {
    std::vector<uint8_t> damaged = bytes;
    const size_t at = random() % damaged.size();
    damaged[at] ^= static_cast<uint8_t>(1 + random() % 255);
    auto decoded = Decode(damaged);
    ASSERT_FALSE(decoded.ok()) << "flip at byte " << at << " went unnoticed";
  }
}

TEST(PcmzStreamTest, AnotherVersionIsRefusedByName) {
  std::vector<uint8_t> bytes = SmallStream();
  bytes[4] = 2;
  auto decoded = Decode(bytes);
  ASSERT_FALSE(decoded.ok());
  EXPECT_NE(decoded.status().message().find("version 2"), std::string::npos);
}

// Rewrites the frame at `offset` with `body`, its CRC made right, so only the content lies.
std::vector<uint8_t> WithFrameBody(const std::vector<uint8_t>& bytes, size_t offset,
                                   const std::vector<uint8_t>& body) {
  uint32_t length;
  std::memcpy(&length, &bytes[offset + 1], 4);
  std::vector<uint8_t> out(bytes.begin(), bytes.begin() + offset);
  out.push_back(bytes[offset]);
  const uint32_t new_length = static_cast<uint32_t>(body.size());
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(new_length >> (8 * i)));
  out.insert(out.end(), body.begin(), body.end());
  const uint32_t crc = Crc32c(std::span(out).subspan(offset));
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(crc >> (8 * i)));
  out.insert(out.end(), bytes.begin() + offset + 9 + length, bytes.end());
  return out;
}

struct FrameAt {
  size_t offset;
  std::vector<uint8_t> body;
};
std::vector<FrameAt> Frames(const std::vector<uint8_t>& bytes) {
  std::vector<FrameAt> frames;
  for (size_t at = kPreambleSize; at < bytes.size();) {
    uint32_t length;
    std::memcpy(&length, &bytes[at + 1], 4);
    frames.push_back(
        {at, std::vector<uint8_t>(bytes.begin() + at + 5, bytes.begin() + at + 5 + length)});
    at += 9 + length;
  }
  return frames;
}

TEST(PcmzStreamTest, CountsThatLieAreErrorsEvenWithGoodChecksums) {
  const std::vector<uint8_t> bytes = SmallStream();
  const std::vector<FrameAt> frames = Frames(bytes);
  ASSERT_EQ(frames.size(), 4u);  // header, two blocks, end
  for (uint32_t count : {1u, 149u, 151u, 1000u, 0xFFFFFFFFu}) {
    std::vector<uint8_t> body = frames[1].body;
    std::memcpy(body.data(), &count, 4);
    auto decoded = Decode(WithFrameBody(bytes, frames[1].offset, body));
    ASSERT_FALSE(decoded.ok()) << count;
    EXPECT_NE(decoded.status().message().find("block 0"), std::string::npos)
        << decoded.status().ToString();
  }
  std::vector<uint8_t> end = frames[3].body;
  end[0] ^= 1;  // 301 points
  EXPECT_FALSE(Decode(WithFrameBody(bytes, frames[3].offset, end)).ok());
  std::vector<uint8_t> header = frames[0].body;
  // The declared total (after planes, step and origin: byte 1 + 8 + 24 + 8) claims 299.
  const uint64_t total = 299;
  std::memcpy(header.data() + 41, &total, 8);
  auto lied = Decode(WithFrameBody(bytes, frames[0].offset, header));
  ASSERT_FALSE(lied.ok());
  EXPECT_NE(lied.status().message().find("299 the header declares"), std::string::npos)
      << lied.status().ToString();
}

TEST(PcmzStreamTest, GarbagePayloadsWithGoodChecksumsNeverCrash) {
  const std::vector<uint8_t> bytes = SmallStream();
  const std::vector<FrameAt> frames = Frames(bytes);
  std::mt19937_64 random(77);
  int decoded_anyway = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> body = frames[1].body;
    const int flips = 1 + trial % 8;
    for (int f = 0; f < flips; ++f) body[4 + random() % (body.size() - 4)] ^= 1 << (random() % 8);
    auto decoded = Decode(WithFrameBody(bytes, frames[1].offset, body));
    // Bytes that still decode to exactly the block's points are a cloud, not a crash.
    if (decoded.ok()) {
      ++decoded_anyway;
      EXPECT_EQ(decoded->points.size(), 300u);
    }
  }
  std::printf("%d of 2000 damaged payloads still decoded to 300 points\n", decoded_anyway);
}

}  // namespace
}  // namespace pcm::codec
