// Private to core/io: the PLY header (format, elements, properties, comments) and its parser.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/status.h"
#include "core/io/file_reader.h"

namespace pcm::io_internal {

enum class PlyScalar : uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

// Bytes of one binary value.
size_t PlyScalarSize(PlyScalar type);
bool PlyScalarIsInteger(PlyScalar type);
// The scalar for a header type name: char uchar short ushort int uint float double and the
// sized names int8 ... float64; nullopt for anything else.
std::optional<PlyScalar> PlyScalarFromName(std::string_view name);

enum class PlyEncoding { kAscii, kBinaryLittleEndian, kBinaryBigEndian };
// "ascii", "binary_little_endian", "binary_big_endian".
const char* PlyEncodingName(PlyEncoding encoding);

struct PlyProperty {
  std::string name;
  PlyScalar type = PlyScalar::kFloat32;  // the value type; for a list, the item type
  std::optional<PlyScalar> list_count;   // the count type, set only for list properties
  bool is_list() const { return list_count.has_value(); }
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
  uint64_t header_line = 0;  // where the element was declared

  // Index of the property named `name`, or nullopt.
  std::optional<size_t> Find(std::string_view name) const;
  // Bytes per binary record, or nullopt when a list property makes records vary in size.
  std::optional<size_t> FixedRecordSize() const;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::vector<std::string> comments;  // without "comment "; writer padding comments dropped
  uint64_t end_line = 0;              // line of "end_header"

  // Index of the element named `name`, or nullopt.
  std::optional<size_t> Find(std::string_view name) const;
  // Whether binary values must be byte-swapped on this machine.
  bool NeedsSwap() const;
};

// The comment text the PLY writer pads its header with (see ply_writer.cc); comments starting
// with it are not reported by readers.
inline constexpr std::string_view kPlyPaddingComment = "pcm-padding";

// The longest header ReadPlyHeader accepts, through its "end_header" line: 1 MiB. Real headers
// are a few hundred bytes; this bounds the memory a header may take (about 60 000 properties).
inline constexpr uint64_t kMaxPlyHeaderBytes = uint64_t{1} << 20;

// Reads the header from the start of `file` through "end_header"; the file is left at the
// first body byte. Linear in the header's length. Errors: bad magic, unknown format, unknown
// property types, malformed or unknown lines, duplicate names, missing end_header, a header
// longer than kMaxPlyHeaderBytes.
Result<PlyHeader> ReadPlyHeader(FileReader& file);

}  // namespace pcm::io_internal
