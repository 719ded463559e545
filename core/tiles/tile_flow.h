// The tiled engine's tile scheduler: tiles processed in parallel, their outputs emitted in tile
// order, with a bound on how many tiles are in flight so that memory stays bounded.
#pragma once

#include <cstddef>
#include <functional>

#include "core/base/job_context.h"
#include "core/base/status.h"
#include "core/geometry/point_batch.h"

namespace pcm {

struct TileFlowOptions {
  // Number of tiles, processed and emitted as 0..tiles-1. Default 0: nothing to do.
  size_t tiles = 0;
  // Most tiles between the start of their process and the end of their emit, counting tiles whose
  // output waits for an earlier tile. Bounds memory to about this many tiles' outputs; 1 runs the
  // tiles one after the other. REQUIRES: >= 1. Default 1.
  size_t max_in_flight = 1;
};

// Computes one tile's output. Called concurrently for different tiles, at most once per tile.
using TileProcess = std::function<Result<PointBatch>(size_t tile)>;
// Consumes one tile's output. Called serially (never concurrently), in tile order, but not
// necessarily on the calling thread.
using TileEmit = std::function<Status(size_t tile, PointBatch&& output)>;

// Runs process(tile) for every tile in parallel and emit(tile, output) serially in tile order, each
// tile's emit as soon as it and every tile before it are processed. At most
// options.max_in_flight tiles are in flight at once (see TileFlowOptions).
//
// Threads: runs on the calling thread's task arena, so a caller inside tbb::task_arena::execute
// limits the threads; context.threads is not looked at. Blocks until done.
//
// Errors: returns the first failure in tile order, as the callee returned it: a process error, an
// emit error, or CANCELLED ("cancelled before tile N started" / "... was emitted") when
// context.IsCancelled() is seen before a tile starts or before its output is emitted. Tiles after
// the failure are not emitted and tiles not started yet are not started; tiles already running
// finish and their output is dropped. An exception thrown by process or emit becomes INTERNAL
// naming the tile; none escapes. Returns OK when every tile was emitted (at once when tiles == 0),
// INVALID_ARGUMENT when max_in_flight == 0.
//
// REQUIRES: process and emit are callable.
[[nodiscard]] Status RunTileFlow(const TileFlowOptions& options, const TileProcess& process,
                                 const TileEmit& emit, const JobContext& context = {});

}  // namespace pcm
