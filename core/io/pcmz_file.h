// .pcmz files (docs/pcmz-format.md): pcm's compact-cloud bitstream, read and written in blocks.
// OpenPointFile reads them too (by the "PCMZ" magic or the .pcmz extension); these give the
// codec's figures besides.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/codec/pcmz_stream.h"
#include "core/io/point_file.h"

namespace pcm {

struct PcmzWriteOptions {
  Attributes attributes;              // the planes: normals, tags
  std::vector<std::string> comments;  // kept in the header; "pcm original_points N" also fills
                                      // its field
  Vec3d origin = Vec3d::Zero();
  std::optional<double> precision;  // the grid step; unset: derived from the first block
  double normal_tolerance_degrees = 10;
  uint32_t block_points = 65536;
};

// How a job's output is coded (`--precision`, `--normal-tolerance`), in process or by a server.
struct PcmzCoding {
  std::optional<double> precision;  // the grid step; unset: derived from the first block
  double normal_tolerance_degrees = 10;
};

// The options a job's output of `attributes`, with its header's `comments` and `origin`, is
// written with when coded as `coding`: the one mapping the local writer and a server's encoder
// both use, so that they give the same bytes.
PcmzWriteOptions PcmzWriteOptionsFor(const PcmzCoding& coding, Attributes attributes,
                                     std::vector<std::string> comments, const Vec3d& origin);

// The codec's options for `options`, as OpenPcmzWriter codes with them. INVALID_ARGUMENT for
// options the format cannot hold or a comment with a line break.
Result<codec::PcmzEncodeOptions> PcmzEncodeOptionsFor(const PcmzWriteOptions& options);

struct PcmzWriteStats {
  uint64_t points = 0, blocks = 0, bytes = 0;
  double step = 0;
  double seconds_coding = 0;  // in the codec, not in writing
};

class PcmzFileWriter : public PointSink {
 public:
  virtual PcmzWriteStats stats() const = 0;
};

// Opens a sink that codes its points to `path` through an output file that appears only on
// Commit (core/io/point_file.h's writer contract). INVALID_ARGUMENT for options the format
// cannot hold or a comment with a line break.
Result<std::unique_ptr<PcmzFileWriter>> OpenPcmzWriter(const std::string& path,
                                                       const PcmzWriteOptions& options);

// Writes a .pcmz stream that arrives coded, as a server sends it, to `path`: the same bytes
// OpenPcmzWriter gives for the same points and options. Each Write takes one piece as
// PcmzEncoder emits them (the preamble with the header, then a frame at a time), checked (its
// CRC, its kind in order) before it is written. Commit needs the end frame, and fills the header's
// point count in from it. The file appears only on Commit.
class PcmzFrameWriter {
 public:
  static Result<std::unique_ptr<PcmzFrameWriter>> Open(const std::string& path);
  virtual ~PcmzFrameWriter() = default;
  virtual Status Write(std::span<const uint8_t> piece) = 0;
  virtual Status Commit() = 0;
  virtual uint64_t bytes() const = 0;
  // The points the end frame counts; 0 before it is written.
  virtual uint64_t points() const = 0;
};

class PcmzFileSource : public PointSource {
 public:
  virtual const codec::PcmzHeader& header() const = 0;
  virtual uint64_t file_bytes() const = 0;
  virtual double seconds_decoding() const = 0;  // in the codec, not in reading
};

// Opens a .pcmz file; errors name the file, then the byte offset and the block.
Result<std::unique_ptr<PcmzFileSource>> OpenPcmzFile(const std::string& path,
                                                     const ReadOptions& options = {});

// The header comments of a cloud written to .pcmz: its comments, with the original count parsed
// from "pcm original_points N" (0 when absent or not a number).
uint64_t OriginalPointsIn(const std::vector<std::string>& comments);

}  // namespace pcm
