// The .pcmz parts of the wire contract (proto/pcm/v1/point_cloud.proto): the format version it
// carries, the coding a header asks the output in, and the pieces an upload is cut into.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/base/status.h"
#include "core/codec/pcmz_format.h"
#include "core/io/pcmz_file.h"
#include "pcm/v1/point_cloud.pb.h"

namespace pcm::wire {

// The .pcmz version both ends write and read (docs/pcmz-format.md).
inline constexpr uint32_t kPcmzVersion = codec::kVersion;
// An upload's pieces are at most this long: a frame longer than this goes in several messages.
inline constexpr size_t kPcmzPieceBytes = size_t{1} << 20;

// The output coding `coding`, for this build's format version.
v1::PcmzOutput ToProto(const PcmzCoding& coding);
// The coding a header asks for (unset fields: the writer's defaults). INVALID_ARGUMENT naming the
// field for a format_version other than kPcmzVersion, or a precision or normal tolerance the
// format cannot hold.
Result<PcmzCoding> FromProto(const v1::PcmzOutput& output);

}  // namespace pcm::wire
