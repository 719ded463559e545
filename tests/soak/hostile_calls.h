// The soak run's hostile calls: malformed Simplify and Refine streams, cancels, short deadlines
// and stalled clients, each crafted from a good job's cloud with the generated stub.
#pragma once

#include <array>
#include <string>

#include <grpcpp/grpcpp.h>

#include "core/base/random.h"
#include "pcm/v1/point_cloud.grpc.pb.h"
#include "tests/soak/good_jobs.h"

namespace pcm::soak {

enum class HostileKind {
  kBadChunkLength,    // a chunk's positions not a multiple of 12 bytes
  kSecondHeader,      // a header again after some chunks
  kWrongCount,        // more or fewer points than the header declares
  kNanCoordinate,     // one coordinate NaN
  kDataBeforeHeader,  // a chunk first
  kCancelMidStream,   // cancelled while the cloud goes up
  kCancelMidJob,      // cancelled after the end marker, while the server works or answers
  kShortDeadline,     // a deadline of 50 to 300 ms passes while the cloud goes up
  kStall,             // the header, then nothing: the server's --idle-timeout must end it
};
inline constexpr std::array kHostileKinds = {
    HostileKind::kBadChunkLength, HostileKind::kSecondHeader,     HostileKind::kWrongCount,
    HostileKind::kNanCoordinate,  HostileKind::kDataBeforeHeader, HostileKind::kCancelMidStream,
    HostileKind::kCancelMidJob,   HostileKind::kShortDeadline,    HostileKind::kStall};

// E.g. "bad chunk length".
const char* HostileName(HostileKind kind);

struct HostileResult {
  grpc::Status status;
  double seconds = 0;  // from the call's start to its status
};

// Runs one call of `kind` on `job`'s cloud (a Simplify or Refine job) through `stub`, its random
// choices (which chunk, how long to wait) drawn from `rng`. A stalled call waits up to
// `idle_timeout_seconds` + 10 s (its own deadline) for the server to end it.
HostileResult RunHostileCall(HostileKind kind, const GoodJob& job,
                             v1::PointCloudService::Stub& stub, Rng& rng,
                             double idle_timeout_seconds);

// Whether `result` is what the server must answer to `kind`: INVALID_ARGUMENT for a malformed
// stream; CANCELLED for a cancel (or OK for one that came after the job ended); the deadline's
// DEADLINE_EXCEEDED; for a stall, the server's DEADLINE_EXCEEDED naming --idle-timeout, within
// 5 s of `idle_timeout_seconds`. A refusal (a full server) is none of these: see IsRefusal.
bool IsExpected(HostileKind kind, const HostileResult& result, double idle_timeout_seconds);

// RESOURCE_EXHAUSTED for --max-jobs, or UNAVAILABLE: the server is full (or going away).
bool IsRefusal(grpc::StatusCode code, const std::string& message);

}  // namespace pcm::soak
