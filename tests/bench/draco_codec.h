// The codec benchmark's baseline: Google's Draco (libdraco 1.5.5) encoding a cloud's positions
// only, as a draco::PointCloud, in process.
#pragma once

#include <cstddef>
#include <span>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"

namespace pcm::bench {

// Draco's own default speeds (EncoderOptions: 5 when unset), set explicitly.
inline constexpr int kDracoEncodingSpeed = 5;
inline constexpr int kDracoDecodingSpeed = 5;

struct DracoRoundTrip {
  size_t encoded_bytes = 0;
  double encode_seconds = 0;  // draco::Encoder::EncodePointCloudToBuffer alone (steady clock)
  double decode_seconds = 0;  // draco::Decoder::DecodePointCloudFromBuffer alone
  const char* method = "";    // the encoding Draco chose: "kd-tree" or "sequential"
  PointBatch decoded;         // positions only, in Draco's order (it reorders points)
};

// Encodes `positions` with `quantization_bits` bits per coordinate (Draco's
// SetAttributeQuantization for POSITION, in [1, 30]) at kDracoEncodingSpeed /
// kDracoDecodingSpeed, then decodes the buffer. Building the draco::PointCloud and copying the
// decoded points out are not timed. INTERNAL with Draco's message when Draco fails;
// INVALID_ARGUMENT for bad bits or no points.
Result<DracoRoundTrip> RoundTripThroughDraco(std::span<const Vec3f> positions,
                                             int quantization_bits);

// Draco's quantisation step for these positions at `bits`: its range is the largest extent of
// the bounding box over the three axes (AttributeQuantizationTransform::ComputeParameters, in
// float), and a coordinate is rounded to a multiple of range / (2^bits - 1) from the minimum.
// REQUIRES: positions not empty, bits in [1, 30].
double DracoQuantizationStep(std::span<const Vec3f> positions, int bits);

}  // namespace pcm::bench
