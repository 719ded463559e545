#include "core/codec/range_coder.h"

#include <bit>

namespace pcm {

void RangeEncoder::ShiftLow() {
  if (static_cast<uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const uint8_t carry = static_cast<uint8_t>(low_ >> 32);
    uint8_t pending = cache_;
    do {
      out_.push_back(static_cast<uint8_t>(pending + carry));
      pending = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = static_cast<uint8_t>(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

std::vector<uint8_t> RangeEncoder::Finish() {
  for (int i = 0; i < 5; ++i) ShiftLow();
  // The first byte is always the initial cache's zero: drop it (the decoder starts as if read).
  out_.erase(out_.begin());
  return std::move(out_);
}

RangeDecoder::RangeDecoder(std::span<const uint8_t> bytes) : bytes_(bytes) {
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | NextByte();
}

void ExpGolombModel::Encode(RangeEncoder& coder, uint32_t value) {
  const uint32_t v = value + 1;
  const int length = std::bit_width(v);  // 1 .. 32
  for (int i = 1; i < length; ++i) coder.Encode(prefix_[i - 1], true);
  if (length < kMaxLength) coder.Encode(prefix_[length - 1], false);
  if (length > 1) coder.EncodeBypass(v, length - 1);  // the bits below the leading one
}

uint32_t ExpGolombModel::Decode(RangeDecoder& coder) {
  int length = 1;
  while (length < kMaxLength && coder.Decode(prefix_[length - 1])) ++length;
  if (length == 1) return 0;
  const uint32_t rest = coder.DecodeBypass(length - 1);
  const uint64_t v = (uint64_t{1} << (length - 1)) | rest;
  return static_cast<uint32_t>(v - 1);
}

}  // namespace pcm
