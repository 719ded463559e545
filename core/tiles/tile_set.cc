#include "core/tiles/tile_set.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/tiles/outlier_fence.h"
#include "core/tiles/spill_file.h"
#include "core/tiles/tile_records.h"

namespace pcm {
namespace {

constexpr size_t kParallelGrain = size_t{1} << 13;  // points a task of the counting passes takes

constexpr const char* kSpillName = "spill.pts";

std::string Points(uint64_t n) { return std::to_string(n) + (n == 1 ? " point" : " points"); }

std::string FormatBox(const Box3f& box) {
  std::ostringstream out;
  out << "min (" << box.min.x() << ", " << box.min.y() << ", " << box.min.z() << "), max ("
      << box.max.x() << ", " << box.max.y() << ", " << box.max.z() << ")";
  return out.str();
}

// Reports one pass's progress a few hundred times at most, and at most once a call of Update.
class Throttle {
 public:
  Throttle(const JobContext& context, Phase phase, uint64_t total)
      : context_(context), phase_(phase), total_(total) {}

  void Update(uint64_t done) {
    if (done < next_) return;
    context_.Report(phase_, done, total_);
    // A known total: about 128 steps (more if the total was understated). Unknown: every
    // mebipoint, then every sixteenth of what is done (about 150 reports up to 10^9 points).
    const uint64_t step = total_ > 0 ? std::max(total_, done) / 128
                                     : std::max<uint64_t>(uint64_t{1} << 20, done / 16);
    next_ = done + std::max<uint64_t>(step, 1);
  }
  void Finish(uint64_t done) const { context_.Report(phase_, done, total_); }

 private:
  const JobContext& context_;
  Phase phase_;
  uint64_t total_;
  uint64_t next_ = 0;
};

}  // namespace

// BuildTileSet's state across its passes.
class TileSetBuilder {
 public:
  TileSetBuilder(PointSource& source, TileStorage& storage, const TileSetOptions& options,
                 const JobContext& context)
      : source_(source), storage_(storage), options_(options), context_(context) {
    const Attributes& has = source.info().attributes;
    set_.attributes_ = Attributes{.normals = options.attributes.normals && has.normals,
                                  .features = options.attributes.features && has.features};
    if (options.set_aside_outliers) histogram_.emplace();
  }

  Result<TileSet> Build() {
    const std::optional<uint64_t> declared = source_.info().point_count;
    Throttle spill_progress(context_, Phase::kSpill, declared.value_or(0));
    // A declared count above the budget goes straight to the spill.
    if (!declared || *declared <= options_.InMemoryPoints()) {
      PCM_ASSIGN_OR_RETURN(const bool fits, ReadWhileFits(spill_progress));
      if (fits) return InMemory(spill_progress);
    }
    // The source's own runs when it has them (BuildTileSetFromRuns), else a spill of it.
    std::optional<SpillFile> spill;
    std::vector<const SpillFile*> runs = runs_;
    if (runs.empty()) {
      spill.emplace(storage_, options_.work_dir / kSpillName, set_.attributes_);
      PCM_RETURN_IF_ERROR(SpillRest(*spill, spill_progress));
      runs = {&*spill};
    } else {
      for (const SpillFile* run : runs) set_.points_ += run->points();
      set_.box_ = known_box_;
    }
    PCM_RETURN_IF_ERROR(CheckCloud());
    if (const std::optional<Fence> fence = FenceExcludingSome()) {
      fence_ = fence;
      PCM_RETURN_IF_ERROR(MeasureInside(runs));
    }
    set_.info_ = source_.info();
    set_.root_ = options_.RootAround(set_.box_);
    PCM_ASSIGN_OR_RETURN(set_.plan_, Partition(runs));
    const size_t tiles = set_.plan_.tiles.size();
    auto files = std::make_unique<TileFiles>(storage_, options_.work_dir, tiles, set_.attributes_,
                                             options_.distribute_buffer_bytes / tiles);
    PCM_RETURN_IF_ERROR(Distribute(runs, *files));
    set_.peak_bytes_on_disk_ = (spill ? spill->bytes() : 0) + files->peak_bytes_on_disk();
    if (spill) spill->Remove();
    set_.files_ = std::move(files);
    set_.released_.assign(tiles, false);
    return std::move(set_);
  }

 private:
  // The next chunk of the source, unless the job was cancelled. Checks that the chunk carries
  // the planes its info declared.
  Result<PointBatch> Next(const char* doing) {
    if (context_.IsCancelled()) return CancelledError(std::string("job cancelled while ") + doing);
    Result<PointBatch> chunk = source_.Next();
    if (!chunk.ok() || chunk->empty()) return chunk;
    ++chunks_;
    const Attributes& has = chunk->attributes();
    if ((set_.attributes_.normals && !has.normals) ||
        (set_.attributes_.features && !has.features)) {
      return InternalError("chunk " + std::to_string(chunks_) + " of the source lacks the " +
                           (set_.attributes_.normals && !has.normals ? "normals" : "features") +
                           " its info declares");
    }
    set_.box_.Extend(BoundingBox(chunk->positions()));
    set_.points_ += chunk->size();
    if (histogram_) histogram_->Add(chunk->positions());
    return chunk;
  }

  // The fence of the cloud's bulk when options ask for one and some point lies outside it.
  // REQUIRES: CheckCloud() passed (finite positions).
  std::optional<Fence> FenceExcludingSome() const {
    if (!histogram_) return std::nullopt;
    const std::optional<Fence> fence = histogram_->FenceOfBulk();
    if (!fence || (fence->Contains(set_.box_.min) && fence->Contains(set_.box_.max))) {
      return std::nullopt;
    }
    return fence;
  }

  // The count and box of the runs' points inside fence_, which ForEachChunk keeps.
  Status MeasureInside(std::span<const SpillFile* const> runs) {
    const uint64_t all = set_.points_;
    set_.points_ = 0;
    set_.box_ = Box3f();
    PCM_RETURN_IF_ERROR(ForEachChunk(runs, Phase::kPartition, "setting aside outliers",
                                     [&](const SpillFile&, const PointBatch& chunk, uint64_t) {
                                       set_.points_ += chunk.size();
                                       set_.box_.Extend(BoundingBox(chunk.positions()));
                                       return Status::Ok();
                                     }));
    set_.outliers_ = all - set_.points_;
    return Status::Ok();
  }

  // Reads chunks into memory while the cloud fits one tile: true when the source ended so.
  // Otherwise the chunk that did not fit is left in pending_.
  Result<bool> ReadWhileFits(Throttle& progress) {
    held_ = PointBatch(set_.attributes_);
    if (const auto declared = source_.info().point_count) {
      // At most InMemoryPoints() (Build). File sources check their count against the file's
      // size when they open; a count a stream declares may still be more than the process can
      // have, which is refused here rather than thrown.
      const std::string no_room = "the input declares " + Points(*declared) +
                                  ", more than this process can allocate room for in memory "
                                  "(is the memory limit above what it may use?)";
      try {
        held_.Reserve(static_cast<size_t>(std::min(*declared, options_.InMemoryPoints())));
      } catch (const std::bad_alloc&) {
        return ResourceExhaustedError(no_room);
      } catch (const std::length_error&) {  // beyond a vector's max_size()
        return ResourceExhaustedError(no_room);
      }
    }
    while (true) {
      PCM_ASSIGN_OR_RETURN(PointBatch chunk, Next("reading its input"));
      if (chunk.empty()) return true;
      if (set_.points_ > options_.InMemoryPoints()) {
        pending_ = std::move(chunk);
        return false;
      }
      held_.AppendAll(chunk);
      progress.Update(set_.points_);
    }
  }

  Result<TileSet> InMemory(const Throttle& progress) {
    progress.Finish(set_.points_);
    PCM_RETURN_IF_ERROR(CheckCloud());
    if (const std::optional<Fence> fence = FenceExcludingSome()) {
      set_.outliers_ = RemoveOutside(*fence, held_);
      set_.points_ = held_.size();
      set_.box_ = BoundingBox(held_.positions());
    }
    set_.info_ = source_.info();
    set_.root_ = options_.RootAround(set_.box_);
    set_.plan_.count_level = 0;
    set_.plan_.tiles = {Tile{NodeKey(), set_.points_}};
    set_.in_memory_ = std::move(held_);
    set_.released_.assign(1, false);
    return std::move(set_);
  }

  // Pass 1: what was held, the chunk that did not fit, then the rest of the source.
  Status SpillRest(SpillFile& spill, Throttle& progress) {
    PCM_RETURN_IF_ERROR(spill.Add(held_));
    held_.Release();
    PCM_RETURN_IF_ERROR(spill.Add(pending_));
    pending_.Release();
    progress.Update(set_.points_);
    while (true) {
      PCM_ASSIGN_OR_RETURN(PointBatch chunk, Next("spilling its input"));
      if (chunk.empty()) break;
      PCM_RETURN_IF_ERROR(spill.Add(chunk));
      progress.Update(set_.points_);
    }
    progress.Finish(set_.points_);
    return spill.Finish();
  }

  Status CheckCloud() const {
    if (set_.points_ == 0) return InvalidArgumentError("the cloud has no points");
    if (!set_.box_.min.allFinite() || !set_.box_.max.allFinite()) {
      return InvalidArgumentError("the cloud's bounding box is not finite: " +
                                  FormatBox(set_.box_) + " over " + Points(set_.points_));
    }
    return Status::Ok();
  }

  // Calls visit(run, chunk, first) for the runs' points in chunks of options_.chunk_points, run
  // after run; `first` counts points over all runs. Points outside fence_ (when set) are left
  // out of the chunks.
  template <typename Visit>
  Status ForEachChunk(std::span<const SpillFile* const> runs, Phase phase, const char* doing,
                      Visit&& visit) {
    uint64_t total = 0;
    for (const SpillFile* run : runs) total += run->points();
    Throttle progress(context_, phase, total);
    PointBatch chunk(set_.attributes_);
    std::vector<uint8_t> staging;
    uint64_t before = 0;  // points of the runs before this one
    for (const SpillFile* run : runs) {
      size_t n = 0;
      for (uint64_t first = 0; first < run->points(); first += n) {
        if (context_.IsCancelled()) {
          return CancelledError(std::string("job cancelled while ") + doing);
        }
        n = static_cast<size_t>(std::min<uint64_t>(options_.chunk_points, run->points() - first));
        PCM_RETURN_IF_ERROR(run->ReadBack(first, n, chunk, staging));
        if (fence_) RemoveOutside(*fence_, chunk);
        PCM_RETURN_IF_ERROR(visit(*run, chunk, before + first));
        progress.Update(before + first + n);
      }
      before += run->points();
    }
    progress.Finish(total);
    return Status::Ok();
  }

  // Pass 2: cell counts at a coarse level, merged into tiles.
  Result<TilePlan> Partition(std::span<const SpillFile* const> runs) {
    const int level = CountLevelFor(set_.points_, options_.tile_budget);
    // Counted in parallel, each thread into its own counts (merged, they do not depend on how the
    // points were split).
    tbb::enumerable_thread_specific<CellCounts> local(
        [&] { return CellCounts(set_.root_, level); });
    PCM_RETURN_IF_ERROR(ForEachChunk(
        runs, Phase::kPartition, "partitioning its input",
        [&](const SpillFile&, const PointBatch& chunk, uint64_t) {
          const auto positions = chunk.positions();
          tbb::parallel_for(tbb::blocked_range<size_t>(0, positions.size(), kParallelGrain),
                            [&](const tbb::blocked_range<size_t>& r) {
                              local.local().Add(positions.subspan(r.begin(), r.size()));
                            });
          return Status::Ok();
        }));
    CellCounts counts(set_.root_, level);
    for (const CellCounts& part : local) counts.Merge(part);
    return PlanTiles(counts, options_.tile_budget);
  }

  // Pass 3: each point to its tile's file.
  Status Distribute(std::span<const SpillFile* const> runs, TileFiles& files) {
    const TilePlan& plan = set_.plan_;
    std::vector<int64_t> tile_of;
    const TileLookup lookup(plan, set_.root_);
    PCM_RETURN_IF_ERROR(ForEachChunk(
        runs, Phase::kDistribute, "distributing its input",
        [&](const SpillFile& run, const PointBatch& chunk, uint64_t first) {
          // Each point's tile, found in parallel; then the points appended in order, encoded in
          // parallel.
          tile_of.resize(chunk.size());
          tbb::parallel_for(tbb::blocked_range<size_t>(0, chunk.size(), kParallelGrain),
                            [&](const tbb::blocked_range<size_t>& r) {
                              for (size_t i = r.begin(); i < r.end(); ++i) {
                                tile_of[i] = lookup.TileOf(chunk.positions()[i]);
                              }
                            });
          for (size_t i = 0; i < chunk.size(); ++i) {
            if (tile_of[i] < 0) {
              return InternalError(run.path().string() + ": point " + std::to_string(first + i) +
                                   " lies in no tile of the plan");
            }
          }
          PCM_RETURN_IF_ERROR(files.Add(chunk, tile_of));
          return Status::Ok();
        }));
    return files.Flush();
  }

  PointSource& source_;
  TileStorage& storage_;
  const TileSetOptions& options_;
  const JobContext& context_;
  TileSet set_;
  PointBatch held_;     // the fast path's points
  PointBatch pending_;  // the chunk that did not fit
  uint64_t chunks_ = 0;
  std::optional<CoordinateHistogram> histogram_;  // of the source's points, to fence outliers
  std::optional<Fence> fence_;                    // set when some point lies outside it
  std::vector<const SpillFile*> runs_;  // BuildTileSetFromRuns: the source's runs, and their box
  Box3f known_box_;

  friend Result<TileSet> BuildTileSetFromRuns(std::vector<const SpillFile*> runs, const Box3f& box,
                                              const CloudInfo& info, TileStorage& storage,
                                              const TileSetOptions& options,
                                              const JobContext& context);
};

namespace {

Status ValidateTileSetOptions(const TileSetOptions& options) {
  if (options.tile_budget < 1) return InvalidArgumentError("tile_budget is 0, must be >= 1");
  if (options.chunk_points < 1) return InvalidArgumentError("chunk_points is 0, must be >= 1");
  if (!(options.root_shift >= 0) || !std::isfinite(options.root_shift)) {
    return InvalidArgumentError("root shift is " + std::to_string(options.root_shift) +
                                ": it must be finite and at least 0");
  }
  if (!(options.margin >= 0) || !std::isfinite(options.margin)) {
    return InvalidArgumentError("margin is " + std::to_string(options.margin) +
                                ", must be finite and >= 0");
  }
  return Status::Ok();
}

}  // namespace

Result<TileSet> BuildTileSet(PointSource& source, TileStorage& storage,
                             const TileSetOptions& options, const JobContext& context) {
  PCM_RETURN_IF_ERROR(ValidateTileSetOptions(options));
  return TileSetBuilder(source, storage, options, context).Build();
}

Result<TileSet> BuildTileSetFromRuns(std::vector<const SpillFile*> runs, const Box3f& box,
                                     const CloudInfo& info, TileStorage& storage,
                                     const TileSetOptions& options, const JobContext& context) {
  PCM_RETURN_IF_ERROR(ValidateTileSetOptions(options));
  const std::unique_ptr<PointSource> source = ReadSpills(runs, info, options.chunk_points);
  TileSetBuilder builder(*source, storage, options, context);
  builder.runs_ = std::move(runs);
  builder.known_box_ = box;
  return builder.Build();
}

Result<PointBatch> TileSet::Read(size_t tile) {
  if (tile >= tiles()) {
    return OutOfRangeError("tile " + std::to_string(tile) + " of " + std::to_string(tiles()));
  }
  if (released_[tile]) {
    return FailedPreconditionError("tile " + std::to_string(tile) + " was released");
  }
  if (files_ != nullptr) return files_->Read(tile);
  if (!in_memory_) {
    return FailedPreconditionError("tile 0 of a cloud in memory was already read");
  }
  PointBatch points = std::move(*in_memory_);
  in_memory_.reset();
  return points;
}

void TileSet::Release(size_t tile) {
  if (tile >= tiles() || released_[tile]) return;
  released_[tile] = true;
  if (files_ != nullptr) {
    files_->Release(tile);
  } else {
    in_memory_.reset();
  }
}

}  // namespace pcm
