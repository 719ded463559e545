#include "core/codec/range_coder.h"

#include <gtest/gtest.h>

#include <random>
#include <string_view>

#include "core/codec/crc32c.h"

namespace pcm {
namespace {

TEST(Crc32cTest, MatchesTheStandardCheckValue) {
  constexpr std::string_view kCheck = "123456789";
  const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(kCheck.data()),
                                       kCheck.size());
  EXPECT_EQ(Crc32c(bytes), 0xE3069283u);
  // Continues across pieces, whatever the split (the 8-byte loop and the tail).
  for (size_t split = 0; split <= bytes.size(); ++split) {
    EXPECT_EQ(Crc32c(bytes.subspan(split), Crc32c(bytes.first(split))), 0xE3069283u) << split;
  }
}

TEST(RangeCoderTest, RoundTripsSkewedBitsBypassBitsAndNumbers) {
  std::mt19937_64 random(11);
  std::bernoulli_distribution rare(0.03);
  std::geometric_distribution<uint32_t> small(0.2);
  std::vector<bool> bits;
  std::vector<uint32_t> raw, numbers;
  RangeEncoder encoder;
  BitModel model[2];
  ExpGolombModel golomb;
  for (int i = 0; i < 20000; ++i) {
    const bool bit = rare(random);
    bits.push_back(bit);
    encoder.Encode(model[i & 1], bit);
    raw.push_back(static_cast<uint32_t>(random()) & 0x1FFF);
    encoder.EncodeBypass(raw.back(), 13);
    numbers.push_back(i % 97 == 0 ? 0xFFFFFFF0u : small(random));
    golomb.Encode(encoder, numbers.back());
  }
  const std::vector<uint8_t> bytes = encoder.Finish();
  RangeDecoder decoder(bytes);
  BitModel decode_model[2];
  ExpGolombModel decode_golomb;
  for (int i = 0; i < 20000; ++i) {
    ASSERT_EQ(decoder.Decode(decode_model[i & 1]), bits[i]) << i;
    ASSERT_EQ(decoder.DecodeBypass(13), raw[i]) << i;
    ASSERT_EQ(decode_golomb.Decode(decoder), numbers[i]) << i;
  }
  EXPECT_FALSE(decoder.overrun());
}

TEST(RangeCoderTest, SkewedBitsCostAboutTheirEntropy) {
  std::mt19937_64 random(5);
  std::bernoulli_distribution rare(0.05);
  RangeEncoder encoder;
  BitModel model;
  constexpr int kBits = 100000;
  for (int i = 0; i < kBits; ++i) encoder.Encode(model, rare(random));
  const double bits = 8.0 * encoder.Finish().size();
  const double entropy = kBits * 0.2864;  // H(0.05) bits
  EXPECT_LT(bits, 1.06 * entropy);
  EXPECT_GT(bits, 0.95 * entropy);
}

TEST(RangeCoderTest, ReadingPastTheBytesIsFlaggedAndEnds) {
  RangeEncoder encoder;
  BitModel model;
  for (int i = 0; i < 1000; ++i) encoder.Encode(model, i % 3 == 0);
  std::vector<uint8_t> bytes = encoder.Finish();
  bytes.resize(bytes.size() / 2);
  RangeDecoder decoder(bytes);
  BitModel decode_model;
  for (int i = 0; i < 1000; ++i) decoder.Decode(decode_model);
  EXPECT_TRUE(decoder.overrun());
  // A corrupt prefix cannot make the number decoder spin: at most 32 prefix decisions.
  ExpGolombModel golomb;
  const std::vector<uint8_t> all_ones(64, 0xFF);
  RangeDecoder ones(all_ones);
  golomb.Decode(ones);
}

}  // namespace
}  // namespace pcm
