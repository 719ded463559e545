#include "server/pcmz_wire.h"

#include <fmt/format.h>

namespace pcm::wire {

v1::PcmzOutput ToProto(const PcmzCoding& coding) {
  v1::PcmzOutput output;
  if (coding.precision) output.set_precision(*coding.precision);
  output.set_normal_tolerance_degrees(coding.normal_tolerance_degrees);
  output.set_format_version(kPcmzVersion);
  return output;
}

Result<PcmzCoding> FromProto(const v1::PcmzOutput& output) {
  if (output.format_version() != kPcmzVersion) {
    return InvalidArgumentError(
        fmt::format("header: pcmz_output.format_version {}: this server writes .pcmz version {}",
                    output.format_version(), kPcmzVersion));
  }
  PcmzCoding coding;
  if (output.has_precision()) coding.precision = output.precision();
  if (output.has_normal_tolerance_degrees()) {
    coding.normal_tolerance_degrees = output.normal_tolerance_degrees();
  }
  // The writer's own checks, on options that differ from a job's only in fields never refused.
  const Result<codec::PcmzEncodeOptions> valid =
      PcmzEncodeOptionsFor(PcmzWriteOptionsFor(coding, {}, {}, Vec3d::Zero()));
  if (!valid.ok()) return valid.status().WithContext("header: pcmz_output");
  return coding;
}

}  // namespace pcm::wire
