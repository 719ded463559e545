// Adaptive binary arithmetic coding: a range coder (carry-less, byte-wise output, as LZMA's) over
// binary models that learn the probability of each decision as the data goes by. Every plane of a
// .pcmz block is coded through it (docs/pcmz-format.md, "Entropy coding").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace pcm {

// The probability that the next decision is 0, in units of 2^-16, learnt from the decisions seen:
// fast at first (a shift of 4), slower once 16 and then 32 decisions are in (5, then 6), so that
// a model adapts within a few decisions and then averages over many.
class BitModel {
 public:
  uint32_t p0() const { return p0_; }
  void Update(bool bit) {
    const int shift = kShifts[seen_];
    seen_ += seen_ < 32;
    // The shift never goes below 4, so p0 stays within [15, 65521]: never certain.
    if (bit) {
      p0_ -= p0_ >> shift;
    } else {
      p0_ += (65536 - p0_) >> shift;
    }
  }

 private:
  // 4 for the first 16 decisions, 5 for the next 16, then 6.
  static constexpr uint8_t kShifts[33] = {4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 4, 5,
                                          5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 5, 6};
  uint32_t p0_ = 32768;
  uint8_t seen_ = 0;
};

class RangeEncoder {
 public:
  void Encode(BitModel& model, bool bit) {
    const uint32_t bound = (range_ >> 16) * model.p0();
    if (bit) {
      low_ += bound;
      range_ -= bound;
    } else {
      range_ = bound;
    }
    model.Update(bit);
    Normalize();
  }
  // The low `bits` bits of `value`, most significant first, each at probability 1/2.
  void EncodeBypass(uint32_t value, int bits) {
    for (int b = bits - 1; b >= 0; --b) {
      range_ >>= 1;
      if ((value >> b) & 1) low_ += range_;
      Normalize();
    }
  }
  // Flushes the coder and returns its bytes; the encoder is then spent.
  std::vector<uint8_t> Finish();
  size_t bytes_so_far() const { return out_.size(); }

 private:
  void Normalize() {
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      ShiftLow();
    }
  }
  void ShiftLow();

  uint64_t low_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  uint8_t cache_ = 0;
  uint64_t cache_size_ = 1;
  std::vector<uint8_t> out_;
};

// Reads what RangeEncoder wrote. Reading past the end of the bytes yields zeros and sets
// overrun(): the bytes were cut or corrupted, and whatever was decoded is not to be trusted.
class RangeDecoder {
 public:
  explicit RangeDecoder(std::span<const uint8_t> bytes);

  bool Decode(BitModel& model) {
    const uint32_t bound = (range_ >> 16) * model.p0();
    bool bit;
    if (code_ < bound) {
      range_ = bound;
      bit = false;
    } else {
      code_ -= bound;
      range_ -= bound;
      bit = true;
    }
    model.Update(bit);
    Normalize();
    return bit;
  }
  uint32_t DecodeBypass(int bits) {
    uint32_t value = 0;
    for (int b = 0; b < bits; ++b) {
      range_ >>= 1;
      const bool bit = code_ >= range_;
      if (bit) code_ -= range_;
      value = (value << 1) | bit;
      Normalize();
    }
    return value;
  }
  // Whether the decoder has needed more bytes than it was given (beyond the encoder's flush).
  bool overrun() const { return overrun_; }
  // Whether the code stayed below the range, as it does for every stream the encoder wrote.
  bool consistent() const { return code_ < range_; }

 private:
  uint8_t NextByte() {
    if (next_ < bytes_.size()) return bytes_[next_++];
    overrun_ = true;
    return 0;
  }
  void Normalize() {
    while (range_ < (1u << 24)) {
      range_ <<= 8;
      code_ = (code_ << 8) | NextByte();
    }
  }

  std::span<const uint8_t> bytes_;
  size_t next_ = 0;
  uint32_t code_ = 0;
  uint32_t range_ = 0xFFFFFFFFu;
  bool overrun_ = false;
};

// Unsigned numbers, small ones cheap: an Exp-Golomb code whose prefix (the bit length) is coded
// with a model a position and whose remaining bits go at probability 1/2. Values up to 2^32 - 2.
class ExpGolombModel {
 public:
  static constexpr int kMaxLength = 32;
  void Encode(RangeEncoder& coder, uint32_t value);
  // Decodes a value; a prefix longer than any value this code writes is capped (the decoder's
  // overrun or the caller's bounds then reject the data), so a corrupted stream cannot spin.
  uint32_t Decode(RangeDecoder& coder);

 private:
  BitModel prefix_[kMaxLength];
};

}  // namespace pcm
