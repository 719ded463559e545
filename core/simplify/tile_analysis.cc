#include "core/simplify/tile_analysis.h"

#include <algorithm>
#include <span>
#include <utility>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/base/prefault.h"
#include "core/base/random.h"
#include "core/features/pca.h"

namespace pcm::simplify_internal {
namespace {

// Per-leaf state of the tile and its halo (indexed as view.tree's leaves) while it is analysed.
struct LeafTable {
  std::vector<LeafSummary> summaries;
  std::vector<Vec3f> normals;  // unit, not yet oriented
  std::vector<Vec3f> centroids;
  std::vector<float> top_z;  // the largest z of each leaf's points
  std::vector<LeafGeometry> geometries;
};

// Collects the frames of crease and corner leaves from parallel loops.
class GeometryCollector {
 public:
  void Add(uint32_t leaf, const LeafGeometry& geometry) {
    local_.local().emplace_back(leaf, geometry);
  }
  // Appends the frames to `table` in leaf order and points each leaf's summary at its frame.
  void MoveInto(LeafTable& table) {
    std::vector<std::pair<uint32_t, LeafGeometry>> all;
    for (auto& part : local_) {
      all.insert(all.end(), part.begin(), part.end());
      part.clear();
    }
    std::sort(all.begin(), all.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [leaf, geometry] : all) {
      table.summaries[leaf].geometry = static_cast<uint32_t>(table.geometries.size());
      table.geometries.push_back(geometry);
    }
  }

 private:
  tbb::enumerable_thread_specific<std::vector<std::pair<uint32_t, LeafGeometry>>> local_;
};

std::span<const Vec3f> LeafPoints(const PointBatch& cloud, const Leaf& leaf) {
  return cloud.positions().subspan(leaf.begin, leaf.count);
}

uint64_t LeafSeed(const SimplifyOptions& options, const Leaf& leaf) {
  return SeedFor(options.seed, leaf.key.value());
}

bool IsFeature(LeafClass c) { return c == LeafClass::kCrease || c == LeafClass::kCorner; }

struct Inputs {
  const TileView& view;
  const SimplifyOptions& options;
  const JobContext& context;
  bool Own(uint32_t leaf) const { return leaf >= view.own_begin && leaf < view.own_end; }
};

// A special leaf is analysed over its neighbourhood: its points and those of its `adjacent`
// leaves (§4.4.6, "handled by their neighbours"). `points` is scratch.
LeafFeatures AnalyzeNeighbourhood(const Inputs& in, size_t leaf, std::span<const uint32_t> adjacent,
                                  std::vector<Vec3f>& points) {
  const auto leaves = in.view.tree.leaves();
  const auto own = LeafPoints(in.view.cloud, leaves[leaf]);
  points.assign(own.begin(), own.end());
  for (uint32_t j : adjacent) {
    const auto theirs = LeafPoints(in.view.cloud, leaves[j]);
    points.insert(points.end(), theirs.begin(), theirs.end());
  }
  ClassifyOptions classify = in.options.classify;
  classify.special_below = 0;
  LeafFeatures features = AnalyzeLeaf(points, classify, LeafSeed(in.options, leaves[leaf]));
  if (points.size() < in.options.classify.special_below) {
    features.leaf_class = LeafClass::kFlat;  // isolated: too few points around to say more
    features.fit.plane_count = 0;
  }
  return features;
}

float TopZ(std::span<const Vec3f> points) {
  float top = -std::numeric_limits<float>::infinity();
  for (const Vec3f& p : points) top = std::max(top, p.z());
  return top;
}

// Classes from each leaf's own points, for the tile's leaves and its halo's (whose classes and
// centroids the tile's special leaves read); frames only for the tile's.
LeafTable AnalyzeLeaves(const Inputs& in, GeometryCollector& frames) {
  const auto leaves = in.view.tree.leaves();
  LeafTable table;
  ResizeForWriting(table.summaries, leaves.size());
  AssignForWriting(table.normals, leaves.size(), Vec3f(Vec3f::UnitZ()));
  ResizeForWriting(table.centroids, leaves.size());
  ResizeForWriting(table.top_z, leaves.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 256), [&](const auto& range) {
    if (in.context.IsCancelled()) return;
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const auto points = LeafPoints(in.view.cloud, leaves[i]);
      table.top_z[i] = TopZ(points);
      if (points.size() < in.options.classify.special_below) {
        table.centroids[i] = AnalyzePoints(points).mean.cast<float>();
        continue;  // resolved with its neighbours, once all leaves are known
      }
      const LeafFeatures features =
          AnalyzeLeaf(points, in.options.classify, LeafSeed(in.options, leaves[i]));
      LeafSummary& summary = table.summaries[i];
      summary.leaf_class = summary.acts_as = features.leaf_class;
      summary.rule = features.rule;
      summary.flat_weight =
          static_cast<uint8_t>(FlatLeafWeight(features.eigen.l0(), in.options.keep));
      const LeafGeometry geometry = MakeLeafGeometry(features);
      table.normals[i] = geometry.normal.cast<float>();
      table.centroids[i] = features.eigen.mean.cast<float>();
      if (IsFeature(features.leaf_class) && in.Own(static_cast<uint32_t>(i))) {
        frames.Add(static_cast<uint32_t>(i), geometry);
      }
    }
  });
  return table;
}

// Special leaves (thesis §4.4.6): classified by their neighbourhood; a crease or corner one
// merges into the nearest crease or corner leaf next to it, if any; the others are simplified
// by their neighbourhood's class from their own points.
void ResolveSpecialLeaf(const Inputs& in, size_t i, std::span<const uint32_t> adjacent,
                        std::vector<Vec3f>& scratch, LeafTable& table, GeometryCollector& frames) {
  LeafSummary& summary = table.summaries[i];
  const LeafFeatures around = AnalyzeNeighbourhood(in, i, adjacent, scratch);
  LeafGeometry geometry = MakeLeafGeometry(around);
  table.normals[i] = geometry.normal.cast<float>();
  const Leaf& leaf = in.view.tree.leaves()[i];
  const auto points = LeafPoints(in.view.cloud, leaf);
  const bool feature_inside =
      FeatureCrossesLeaf(geometry, points, in.view.tree.root().CellSide(leaf.key.level()));
  summary.acts_as = feature_inside ? around.leaf_class : LeafClass::kFlat;
  if (!IsFeature(summary.acts_as)) return;
  const Vec3f& centroid = table.centroids[i];
  float nearest = std::numeric_limits<float>::infinity();
  for (uint32_t j : adjacent) {
    if (!IsFeature(table.summaries[j].leaf_class)) continue;  // own class: never special
    const float d = (table.centroids[j] - centroid).squaredNorm();
    if (d < nearest) nearest = d, summary.merged_into = j;
  }
  if (summary.merged_into == kNone) {
    geometry.mean = AnalyzePoints(points).mean;  // simplified from its own points
    frames.Add(static_cast<uint32_t>(i), geometry);
  }
}

LinkEnd EndOf(const LeafTable& table, const BlockOrientation& o, uint32_t leaf) {
  return LinkEnd{table.normals[leaf], table.centroids[leaf], o.sign[leaf - o.first_leaf]};
}

}  // namespace

Result<TileAnalysis> AnalyzeTile(const TileView& view, const SimplifyOptions& options,
                                 const JobContext& context) {
  const Inputs in{view, options, context};
  const auto leaves = view.tree.leaves();
  GeometryCollector frames;
  LeafTable table = AnalyzeLeaves(in, frames);
  if (context.IsCancelled()) return CancelledError("simplify cancelled while classifying leaves");
  LeafOrienter orienter(
      LeafFrames{table.normals, table.centroids, table.top_z},
      OrientationBlocks(leaves.subspan(view.own_begin, view.own_end - view.own_begin), view.key,
                        view.own_begin));
  struct Scratch {
    AdjacencyRows rows;
    std::vector<Vec3f> points;
    std::vector<uint32_t> beside;  // the tile's leaves adjacent to halo leaves
  };
  tbb::enumerable_thread_specific<Scratch> scratches;
  // Each block as soon as its special leaves are resolved: both read its adjacency.
  tbb::parallel_for(uint32_t{0}, orienter.blocks(), [&](uint32_t block) {
    if (context.IsCancelled()) return;
    Scratch& scratch = scratches.local();
    const uint32_t begin = orienter.BlockBegin(block), end = orienter.BlockEnd(block);
    view.tree.AdjacentRange(begin, end, scratch.rows);
    for (uint32_t i = begin; i < end; ++i) {
      const auto row = scratch.rows.Of(i);
      if (std::any_of(row.begin(), row.end(), [&](uint32_t j) { return !in.Own(j); })) {
        scratch.beside.push_back(i);
      }
      if (table.summaries[i].leaf_class != LeafClass::kSpecial) continue;
      ResolveSpecialLeaf(in, i, row, scratch.points, table, frames);
    }
    orienter.OrientBlock(block, scratch.rows);
  });
  if (context.IsCancelled()) return CancelledError("simplify cancelled while orienting leaves");
  frames.MoveInto(table);
  BlockOrientation orientation = std::move(orienter).Take();

  TileAnalysis out;
  const uint32_t first = view.own_begin;
  const bool whole = first == 0 && view.own_end == leaves.size();  // no halo: move, not copy
  if (whole) {
    out.leaves.summaries = std::move(table.summaries);
  } else {
    out.leaves.summaries.assign(table.summaries.begin() + first,
                                table.summaries.begin() + view.own_end);
  }
  for (uint32_t i = first; i < view.own_end; ++i) {
    LeafSummary& s = out.leaves.summaries[i - first];
    if (s.merged_into == kNone) continue;
    if (in.Own(s.merged_into)) {
      s.merged_into -= first;
    } else {
      Leaf source = leaves[i];
      source.begin -= leaves[first].begin;  // in the tile's own points
      out.merges_out.push_back({i - first, source, leaves[s.merged_into].key});
      s.merged_into = kElsewhere;
    }
  }
  out.leaves.geometries = std::move(table.geometries);
  for (uint32_t seed : orientation.part_seed) out.part_top_z.push_back(table.top_z[seed]);
  out.links.reserve(orientation.links.size());
  for (const BlockLink& l : orientation.links) {
    const uint32_t a_part = orientation.part[l.a - first];
    if (in.Own(l.b)) {
      out.links.push_back(ScoreLink(a_part, EndOf(table, orientation, l.a),
                                    orientation.part[l.b - first], EndOf(table, orientation, l.b)));
    } else {
      out.links.push_back(PartLink{a_part, 0, kPending, 1});
      out.pending.push_back({EndOf(table, orientation, l.a), leaves[l.b].key});
    }
  }
  std::vector<BlockLink>().swap(orientation.links);
  std::vector<uint32_t> beside;
  for (const Scratch& s : scratches) beside.insert(beside.end(), s.beside.begin(), s.beside.end());
  std::sort(beside.begin(), beside.end());
  for (uint32_t i : beside) {
    out.boundary.push_back(
        {leaves[i].key, EndOf(table, orientation, i), orientation.part[i - first]});
  }
  if (whole) {
    out.leaves.normals = std::move(table.normals);
  } else {
    out.leaves.normals.assign(table.normals.begin() + first, table.normals.begin() + view.own_end);
  }
  out.leaves.sign = std::move(orientation.sign);
  out.leaves.part = std::move(orientation.part);
  return out;
}

}  // namespace pcm::simplify_internal
