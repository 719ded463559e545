// Private to core/io: decoding binary PLY scalars, reading list counts, skipping whole
// elements and checking for trailing data after the last element read.
#pragma once

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>

#include "core/base/status.h"
#include "core/io/file_reader.h"
#include "core/io/ply_header.h"

namespace pcm::io_internal {

inline uint8_t ByteSwap(uint8_t v) { return v; }
inline uint16_t ByteSwap(uint16_t v) { return __builtin_bswap16(v); }
inline uint32_t ByteSwap(uint32_t v) { return __builtin_bswap32(v); }
inline uint64_t ByteSwap(uint64_t v) { return __builtin_bswap64(v); }

// One binary value of type T at p (no alignment needed), byte-swapped when kSwap.
template <typename T, bool kSwap>
inline T LoadRaw(const uint8_t* p) {
  using Bits = std::conditional_t<
      sizeof(T) == 1, uint8_t,
      std::conditional_t<sizeof(T) == 2, uint16_t,
                         std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
  Bits bits;
  std::memcpy(&bits, p, sizeof(bits));
  if constexpr (kSwap) bits = ByteSwap(bits);
  return std::bit_cast<T>(bits);
}

// A double outside float's range becomes an infinity (a plain cast would be undefined).
inline float NarrowToFloat(double v) {
  if (std::fabs(v) > static_cast<double>(FLT_MAX)) return std::copysign(INFINITY, v);
  return static_cast<float>(v);
}

template <bool kSwap>
inline double LoadAsDouble(const uint8_t* p, PlyScalar type) {
  switch (type) {
    case PlyScalar::kInt8:
      return LoadRaw<int8_t, kSwap>(p);
    case PlyScalar::kUint8:
      return LoadRaw<uint8_t, kSwap>(p);
    case PlyScalar::kInt16:
      return LoadRaw<int16_t, kSwap>(p);
    case PlyScalar::kUint16:
      return LoadRaw<uint16_t, kSwap>(p);
    case PlyScalar::kInt32:
      return LoadRaw<int32_t, kSwap>(p);
    case PlyScalar::kUint32:
      return LoadRaw<uint32_t, kSwap>(p);
    case PlyScalar::kFloat32:
      return LoadRaw<float, kSwap>(p);
    case PlyScalar::kFloat64:
      return LoadRaw<double, kSwap>(p);
  }
  return 0;
}

template <bool kSwap>
inline float LoadAsFloat(const uint8_t* p, PlyScalar type) {
  if (type == PlyScalar::kFloat32) return LoadRaw<float, kSwap>(p);
  return NarrowToFloat(LoadAsDouble<kSwap>(p, type));
}

inline double LoadScalar(const uint8_t* p, PlyScalar type, bool swap) {
  return swap ? LoadAsDouble<true>(p, type) : LoadAsDouble<false>(p, type);
}

// "path: byte <offset now>: truncated: <what>".
Status TruncatedAt(const FileReader& file, const std::string& what);

// Reads one binary list count of `type`; nullopt when the file ends first. A negative count
// is an error naming `property` and its byte offset.
Result<std::optional<uint64_t>> ReadBinaryListCount(FileReader& file, PlyScalar type, bool swap,
                                                    std::string_view property);

// Skips the `count` items of a binary list; false when the file ends first.
Result<bool> SkipBinaryListItems(FileReader& file, PlyScalar item_type, uint64_t count);

// Skips every record of `element`, which must be the next one in the file.
Status SkipPlyElement(FileReader& file, const PlyHeader& header, const PlyElement& element);

// Checks, before any record is read, that a file of known size can hold what the header
// declares for elements [0, end), so no count is trusted with memory the file could not fill.
// A binary element needs count × its record size bytes (for records with lists, the smallest
// record: the counts, no items); an ascii one at least 2 bytes a record ("0\n"). While every
// element so far has fixed-size binary records the check is exact, and a file that ends early is
// refused as the reader would refuse it on reaching its end: "byte B: truncated: the file ends
// after K of N declared points", B the first byte of the record the file cuts. Otherwise only an
// element the whole body could not hold is refused, naming its header line and the file's end.
// Files of unknown size (pipes) pass: their readers allocate as the records arrive.
Status CheckPlyBodySize(const FileReader& file, const PlyHeader& header, size_t end);

// INVALID_ARGUMENT when anything but blank lines (ascii) or any byte (binary) follows;
// `after` says what it follows, e.g. "the 10 declared points".
Status CheckNothingFollows(FileReader& file, const PlyHeader& header, const std::string& after);

}  // namespace pcm::io_internal
