// The server's stream targets: a Simplify, Refine or Compare call's request messages from bytes,
// read and run by the code the server's jobs run (server/stream_source.h, pcmz_upload.h,
// compare_upload.h, job_output.h), without gRPC's transport.
#pragma once

#include <span>

#include "tests/fuzz/targets.h"

namespace pcm::fuzz {

// The bytes as a call's messages: each a 4-byte little-endian length, then that many bytes of the
// serialised request. The stream half-closes where the bytes end (a length the rest cannot hold
// ends it there); a message over the service's 4 MiB limit, or one that does not parse, ends the
// call as gRPC would (CANCELLED).
//
// A Simplify or Refine call (the first byte's low bit: 0 Simplify, 1 Refine, then the messages):
// the header read as the job reactor reads it, the job run on one thread with its output sent to
// a writer that drops it, under a server's limits of kMaxStreamPoints points in and out.
inline constexpr uint64_t kMaxStreamPoints = 20000;
Status RunJobStream(Bytes input, const ScratchDir& scratch);
// A Compare call (messages from the first byte): CompareUpload's header and body, then the
// comparison and its report as the server answers it.
Status RunCompareStream(Bytes input, const ScratchDir& scratch);

// The targets above: job_stream, compare_stream.
std::span<const Target> StreamTargets();

}  // namespace pcm::fuzz
