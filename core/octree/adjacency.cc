// BuildLeafAdjacency. Neighbours(a) holds only same-level or coarser leaves, and same-level
// adjacency is already symmetric, so the symmetric closure of row a is Neighbours(a) followed by
// the strictly finer leaves b with a in Neighbours(b). One parallel pass computes Neighbours into
// per-chunk buffers and counts the finer entries; a second scatters both into the compressed
// rows (finer entries through per-row atomic cursors); sorting those rows then makes the result
// independent of scheduling.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <memory>

#include "core/octree/octree.h"

namespace pcm {
namespace {

constexpr size_t kChunk = 4096;  // leaves per task and per buffer

}  // namespace

LeafAdjacency BuildLeafAdjacency(const Octree& octree) {
  const std::span<const Leaf> leaves = octree.leaves();
  const size_t n = leaves.size();
  LeafAdjacency adjacency;
  adjacency.offsets.assign(n + 1, 0);
  if (n == 0) return adjacency;
  const size_t chunks = (n + kChunk - 1) / kChunk;

  // Pass 1: each chunk's Neighbours rows, concatenated; row sizes (at most 18); finer counts.
  std::vector<std::vector<uint32_t>> rows(chunks);
  std::vector<uint8_t> own(n);
  auto finer = std::make_unique<std::atomic<uint32_t>[]>(n);  // value-initialised to zero
  tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
    std::vector<uint32_t> neighbours;
    std::vector<uint32_t>& row = rows[chunk];
    row.reserve(kChunk * 12);
    for (size_t a = chunk * kChunk; a < std::min(n, (chunk + 1) * kChunk); ++a) {
      octree.Neighbours(static_cast<uint32_t>(a), neighbours);
      own[a] = static_cast<uint8_t>(neighbours.size());
      row.insert(row.end(), neighbours.begin(), neighbours.end());
      const int level = leaves[a].key.level();
      for (const uint32_t b : neighbours) {
        if (leaves[b].key.level() < level) finer[b].fetch_add(1, std::memory_order_relaxed);
      }
    }
  });

  for (size_t a = 0; a < n; ++a) {
    adjacency.offsets[a + 1] =
        adjacency.offsets[a] + own[a] + finer[a].load(std::memory_order_relaxed);
    finer[a].store(0, std::memory_order_relaxed);  // now the cursor of row a's finer entries
  }
  adjacency.targets.resize(adjacency.offsets[n]);
  uint32_t* const targets = adjacency.targets.data();
  const uint64_t* const offsets = adjacency.offsets.data();

  // Pass 2: scatter. Row a is [Neighbours(a), ascending][finer leaves, in any order].
  tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
    const uint32_t* next = rows[chunk].data();
    for (size_t a = chunk * kChunk; a < std::min(n, (chunk + 1) * kChunk); ++a) {
      std::copy_n(next, own[a], targets + offsets[a]);
      const int level = leaves[a].key.level();
      for (const uint32_t* b = next; b != next + own[a]; ++b) {
        if (leaves[*b].key.level() < level) {
          targets[offsets[*b] + own[*b] + finer[*b].fetch_add(1, std::memory_order_relaxed)] =
              static_cast<uint32_t>(a);
        }
      }
      next += own[a];
    }
  });
  std::vector<std::vector<uint32_t>>().swap(rows);

  tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
    for (size_t a = chunk * kChunk; a < std::min(n, (chunk + 1) * kChunk); ++a) {
      if (offsets[a] + own[a] != offsets[a + 1]) {
        std::sort(targets + offsets[a], targets + offsets[a + 1]);
      }
    }
  });
  return adjacency;
}

}  // namespace pcm
