#include "tests/bench/draco_codec.h"

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/point_cloud/point_cloud_builder.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <memory>

namespace pcm::bench {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::unique_ptr<draco::PointCloud> ToDraco(std::span<const Vec3f> positions) {
  draco::PointCloudBuilder builder;
  builder.Start(positions.size());
  const int attribute =
      builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  builder.SetAttributeValuesForAllPoints(attribute, positions.data(), sizeof(Vec3f));
  return builder.Finalize(/*deduplicate_points=*/false);
}

Result<PointBatch> FromDraco(const draco::PointCloud& cloud) {
  const draco::PointAttribute* attribute =
      cloud.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (attribute == nullptr) return InternalError("Draco decoded a cloud without positions");
  PointBatch batch;
  batch.Reserve(cloud.num_points());
  float xyz[3];
  for (draco::PointIndex i(0); i < cloud.num_points(); ++i) {
    attribute->GetValue(attribute->mapped_index(i), xyz);
    batch.Append(Vec3f(xyz[0], xyz[1], xyz[2]));
  }
  return batch;
}

// The encoding method byte of a Draco header ("DRACO", major, minor, geometry type, method).
const char* MethodName(const draco::EncoderBuffer& buffer) {
  constexpr size_t kMethodByte = 8;
  if (buffer.size() <= kMethodByte) return "?";
  switch (buffer.data()[kMethodByte]) {
    case draco::POINT_CLOUD_SEQUENTIAL_ENCODING:
      return "sequential";
    case draco::POINT_CLOUD_KD_TREE_ENCODING:
      return "kd-tree";
    default:
      return "?";
  }
}

}  // namespace

Result<DracoRoundTrip> RoundTripThroughDraco(std::span<const Vec3f> positions,
                                             int quantization_bits) {
  if (quantization_bits < 1 || quantization_bits > 30) {
    return InvalidArgumentError("Draco quantisation bits " + std::to_string(quantization_bits) +
                                ": allowed are 1 to 30");
  }
  if (positions.empty()) return InvalidArgumentError("Draco: no points to encode");
  const std::unique_ptr<draco::PointCloud> cloud = ToDraco(positions);
  if (!cloud) return InternalError("Draco: PointCloudBuilder::Finalize failed");

  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, quantization_bits);
  encoder.SetSpeedOptions(kDracoEncodingSpeed, kDracoDecodingSpeed);
  draco::EncoderBuffer buffer;
  DracoRoundTrip trip;
  auto start = Clock::now();
  const draco::Status encoded = encoder.EncodePointCloudToBuffer(*cloud, &buffer);
  trip.encode_seconds = SecondsSince(start);
  if (!encoded.ok()) return InternalError("Draco encode: " + encoded.error_msg_string());
  trip.encoded_bytes = buffer.size();
  trip.method = MethodName(buffer);

  draco::DecoderBuffer input;
  input.Init(buffer.data(), buffer.size());
  draco::Decoder decoder;
  start = Clock::now();
  auto decoded = decoder.DecodePointCloudFromBuffer(&input);
  trip.decode_seconds = SecondsSince(start);
  if (!decoded.ok()) return InternalError("Draco decode: " + decoded.status().error_msg_string());
  PCM_ASSIGN_OR_RETURN(trip.decoded, FromDraco(*decoded.value()));
  if (trip.decoded.size() != positions.size()) {
    return InternalError("Draco decoded " + std::to_string(trip.decoded.size()) + " points of " +
                         std::to_string(positions.size()));
  }
  return trip;
}

double DracoQuantizationStep(std::span<const Vec3f> positions, int bits) {
  assert(!positions.empty() && bits >= 1 && bits <= 30);
  Vec3f low = positions[0], high = positions[0];
  for (const Vec3f& p : positions) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const float range = (high - low).maxCoeff();  // float, as Draco computes it
  return static_cast<double>(range) / ((1u << bits) - 1);
}

}  // namespace pcm::bench
