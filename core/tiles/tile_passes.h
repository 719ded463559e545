// A tiled pass whose tiles need no order: each processed once, a bounded number at a time.
#pragma once

#include <cstddef>
#include <functional>

#include "core/base/job_context.h"
#include "core/base/status.h"

namespace pcm {

// Runs body(t) for every tile, at most `in_flight` at once, each tile's inner parallel loops
// isolated so that a thread waiting in them never starts another tile. Returns the first error
// in tile order; tiles not started when one fails or the context is cancelled are not started
// (CANCELLED then, naming `what`). Reports `phase` with the tiles done, one report at a time.
// Runs on the calling thread's task arena.
Status ForEachTile(size_t tiles, size_t in_flight, const JobContext& context, Phase phase,
                   const char* what, const std::function<Status(size_t tile)>& body);
// The same, reporting nothing: for a pass inside a phase that reports its own progress.
Status ForEachTile(size_t tiles, size_t in_flight, const JobContext& context, const char* what,
                   const std::function<Status(size_t tile)>& body);

}  // namespace pcm
