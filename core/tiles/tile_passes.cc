#include "core/tiles/tile_passes.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <vector>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

namespace pcm {

namespace {

// Reports `phase` unless it is null.
Status RunTiles(size_t tiles, size_t in_flight, const JobContext& context, const Phase* phase,
                const char* what, const std::function<Status(size_t tile)>& body) {
  std::vector<Status> statuses(tiles);
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex report;
  size_t done = 0;
  if (phase) context.Report(*phase, 0, tiles);
  auto worker = [&] {
    for (size_t t; (t = next.fetch_add(1)) < tiles;) {
      if (failed.load() || context.IsCancelled()) return;
      tbb::this_task_arena::isolate([&] { statuses[t] = body(t); });
      if (!statuses[t].ok()) failed.store(true);
      if (!phase) continue;
      const std::lock_guard<std::mutex> lock(report);
      context.Report(*phase, ++done, tiles);
    }
  };
  tbb::task_group group;
  for (size_t w = 0; w < std::min(tiles, in_flight); ++w) group.run(worker);
  group.wait();
  for (Status& s : statuses) {
    if (!s.ok()) return s;
  }
  if (context.IsCancelled()) return CancelledError(std::string(what) + " cancelled");
  return Status::Ok();
}

}  // namespace

Status ForEachTile(size_t tiles, size_t in_flight, const JobContext& context, Phase phase,
                   const char* what, const std::function<Status(size_t tile)>& body) {
  return RunTiles(tiles, in_flight, context, &phase, what, body);
}

Status ForEachTile(size_t tiles, size_t in_flight, const JobContext& context, const char* what,
                   const std::function<Status(size_t tile)>& body) {
  return RunTiles(tiles, in_flight, context, nullptr, what, body);
}

}  // namespace pcm
