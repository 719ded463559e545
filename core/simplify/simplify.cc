#include "core/simplify/simplify.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/base/prefault.h"
#include "core/base/random.h"
#include "core/features/pca.h"
#include "core/simplify/budget.h"
#include "core/simplify/flat_grid.h"
#include "core/simplify/orientation.h"

namespace pcm {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What the later steps need of each leaf, kept small: a job may have millions of leaves.
struct LeafSummary {
  LeafClass leaf_class = LeafClass::kSpecial;  // from the leaf's own points
  ClassRule rule = ClassRule::kSpecial;
  // The class the leaf is simplified as: its own, or for a special leaf the class of its
  // neighbourhood (its points and its neighbours').
  LeafClass acts_as = LeafClass::kFlat;
  // §4.4.3: curved flat leaves (λ0 above 0.03, 0.075) keep two or three times as many points;
  // special leaves count as flat.
  uint8_t flat_weight = 1;
  uint32_t merged_into = kNone;  // special leaves: the crease or corner leaf taking them
  uint32_t geometry = kNone;     // leaves simplified as crease or corner: their frame's index
};

// Per-leaf state as parallel arrays, so that what orientation alone needs can be freed early.
struct LeafTable {
  std::vector<LeafSummary> summaries;
  std::vector<Vec3f> normals;  // unit, not yet oriented
  std::vector<Vec3f> centroids;
  std::vector<float> top_z;  // the largest z of each leaf's points
  // Frames of the leaves simplified as crease or corner (few), computed once in analysis.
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

// Everything the analysis of one leaf reads: the cloud, the tree and the options.
struct AnalysisInputs {
  const PointBatch& cloud;
  const Octree& octree;
  const SimplifyOptions& options;
};

// A special leaf is analysed over its neighbourhood: its points and those of its `adjacent`
// leaves (§4.4.6, "handled by their neighbours"). `points` is scratch.
LeafFeatures AnalyzeNeighbourhood(const AnalysisInputs& in, size_t leaf,
                                  std::span<const uint32_t> adjacent, std::vector<Vec3f>& points) {
  const auto leaves = in.octree.leaves();
  const auto own = LeafPoints(in.cloud, leaves[leaf]);
  points.assign(own.begin(), own.end());
  for (uint32_t j : adjacent) {
    const auto theirs = LeafPoints(in.cloud, leaves[j]);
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

template <typename Body>
void ForEachLeaf(size_t leaves, Body body) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves, 256), [&](const auto& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) body(i);
  });
}

LeafTable AnalyzeLeaves(const AnalysisInputs& in, GeometryCollector& frames) {
  const auto leaves = in.octree.leaves();
  LeafTable table;
  ResizeForWriting(table.summaries, leaves.size());
  AssignForWriting(table.normals, leaves.size(), Vec3f(Vec3f::UnitZ()));
  ResizeForWriting(table.centroids, leaves.size());
  ResizeForWriting(table.top_z, leaves.size());
  ForEachLeaf(leaves.size(), [&](size_t i) {
    const auto points = LeafPoints(in.cloud, leaves[i]);
    table.top_z[i] = TopZ(points);
    if (points.size() < in.options.classify.special_below) {
      table.centroids[i] = AnalyzePoints(points).mean.cast<float>();
      return;  // resolved with its neighbours, once all leaves are known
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
    if (IsFeature(features.leaf_class)) frames.Add(static_cast<uint32_t>(i), geometry);
  });
  return table;
}

// Special leaves (thesis §4.4.6): classified by their neighbourhood; a crease or corner one
// merges into the nearest crease or corner leaf next to it, if any; the others are simplified
// by their neighbourhood's class from their own points.
void ResolveSpecialLeaf(const AnalysisInputs& in, size_t i, std::span<const uint32_t> adjacent,
                        std::vector<Vec3f>& scratch, LeafTable& table, GeometryCollector& frames) {
  LeafSummary& summary = table.summaries[i];
  const LeafFeatures around = AnalyzeNeighbourhood(in, i, adjacent, scratch);
  LeafGeometry geometry = MakeLeafGeometry(around);
  table.normals[i] = geometry.normal.cast<float>();
  const Leaf& leaf = in.octree.leaves()[i];
  const auto points = LeafPoints(in.cloud, leaf);
  const bool feature_inside =
      FeatureCrossesLeaf(geometry, points, in.octree.root().CellSide(leaf.key.level()));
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

// Classifies every leaf. When `signs` is given, also orients the leaves (LeafOrienter), each
// block as soon as its special leaves are resolved: both read its adjacency, computed once.
LeafTable ClassifyAllLeaves(const AnalysisInputs& in, std::vector<int8_t>* signs) {
  GeometryCollector frames;
  LeafTable table = AnalyzeLeaves(in, frames);
  LeafOrienter orienter(LeafFrames{table.normals, table.centroids, table.top_z});
  struct Scratch {
    AdjacencyRows rows;
    std::vector<Vec3f> points;
  };
  tbb::enumerable_thread_specific<Scratch> scratches;
  tbb::parallel_for(uint32_t{0}, orienter.blocks(), [&](uint32_t block) {
    Scratch& scratch = scratches.local();
    const uint32_t begin = orienter.BlockBegin(block), end = orienter.BlockEnd(block);
    in.octree.AdjacentRange(begin, end, scratch.rows);
    for (uint32_t i = begin; i < end; ++i) {
      if (table.summaries[i].leaf_class != LeafClass::kSpecial) continue;
      ResolveSpecialLeaf(in, i, scratch.rows.Of(i), scratch.points, table, frames);
    }
    if (signs) orienter.OrientBlock(block, scratch.rows);
  });
  frames.MoveInto(table);
  if (signs) *signs = orienter.Finish();
  return table;
}

// The special leaves merged into each leaf, as compressed rows in leaf order.
struct MergeLists {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> members;
  std::span<const uint32_t> Of(size_t leaf) const {
    return {members.data() + offsets[leaf], members.data() + offsets[leaf + 1]};
  }
};

MergeLists BuildMergeLists(const LeafTable& table) {
  const size_t n = table.summaries.size();
  MergeLists lists;
  lists.offsets.assign(n + 1, 0);
  for (const LeafSummary& s : table.summaries) {
    if (s.merged_into != kNone) ++lists.offsets[s.merged_into + 1];
  }
  for (size_t i = 0; i < n; ++i) lists.offsets[i + 1] += lists.offsets[i];
  lists.members.resize(lists.offsets[n]);
  std::vector<uint32_t> fill(lists.offsets.begin(), lists.offsets.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t target = table.summaries[i].merged_into;
    if (target != kNone) lists.members[fill[target]++] = static_cast<uint32_t>(i);
  }
  return lists;
}

// Whether a leaf's points are sampled by the flat grid (FlatGridDensity) rather than by its own
// selection: leaves simplified as flat. Only crease and corner leaves take merged leaves.
bool OnFlatGrid(const LeafSummary& s) { return s.merged_into == kNone && !IsFeature(s.acts_as); }

std::vector<LeafBudget> MakeBudgets(const Octree& octree, const LeafTable& table,
                                    const MergeLists& merges, const KeepCounts& keep) {
  const auto leaves = octree.leaves();
  std::vector<LeafBudget> budgets(leaves.size());
  for (size_t i = 0; i < leaves.size(); ++i) {
    const LeafSummary& s = table.summaries[i];
    LeafBudget& b = budgets[i];
    if (s.merged_into != kNone) {
      b = LeafBudget{0, 0, 1};
      continue;
    }
    uint32_t available = leaves[i].count;
    for (uint32_t m : merges.Of(i)) available += leaves[m].count;
    switch (s.acts_as) {
      case LeafClass::kCrease:
        b = {keep.crease_minimum, available, keep.feature_weight};
        break;
      case LeafClass::kCorner:
        b = {keep.corner_minimum, available, keep.feature_weight};
        break;
      default:
        b = {0, available, static_cast<float>(s.flat_weight)};
    }
  }
  return budgets;
}

// The flat grid's density for each leaf: its budget weight when on the grid, else 0.
std::vector<uint8_t> FlatGridDensity(const LeafTable& table) {
  std::vector<uint8_t> density(table.summaries.size(), 0);
  for (size_t i = 0; i < density.size(); ++i) {
    const LeafSummary& s = table.summaries[i];
    if (OnFlatGrid(s)) density[i] = s.flat_weight;
  }
  return density;
}

// Where each leaf's points start in the sorted grid selection; entry n is its size.
std::vector<uint32_t> GridRanges(std::span<const Leaf> leaves, std::span<const uint32_t> chosen) {
  std::vector<uint32_t> begin(leaves.size() + 1);
  size_t at = 0;
  for (size_t i = 0; i < leaves.size(); ++i) {
    begin[i] = static_cast<uint32_t>(at);
    while (at < chosen.size() && chosen[at] < leaves[i].begin + leaves[i].count) ++at;
  }
  begin[leaves.size()] = static_cast<uint32_t>(at);
  return begin;
}

// Points kept by the flat grid, in leaf order, with their leaves' ranges.
struct GridSelection {
  std::vector<uint32_t> points;
  std::vector<uint32_t> leaf_begin;
  uint32_t CountIn(size_t leaf) const { return leaf_begin[leaf + 1] - leaf_begin[leaf]; }
};

PointBatch SelectPoints(const AnalysisInputs& in, const LeafTable& table, const MergeLists& merges,
                        std::span<const uint32_t> keep, std::span<const int8_t> signs,
                        const GridSelection& grid) {
  const auto leaves = in.octree.leaves();
  const PointBatch& cloud = in.cloud;
  std::vector<uint64_t> offsets(leaves.size() + 1, 0);
  for (size_t i = 0; i < leaves.size(); ++i) offsets[i + 1] = offsets[i] + keep[i];
  PointBatch out(Attributes{.normals = true, .features = true});
  out.Resize(offsets.back());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 256), [&](const auto& range) {
    PointBatch chosen(Attributes{.normals = true, .features = true});
    std::vector<Vec3f> gathered;
    for (size_t i = range.begin(); i != range.end(); ++i) {
      if (keep[i] == 0) continue;
      const LeafSummary& s = table.summaries[i];
      if (OnFlatGrid(s)) {
        const Vec3f normal = table.normals[i] * signs[i];
        for (uint32_t k = 0; k < keep[i]; ++k) {
          const size_t at = offsets[i] + k;
          out.positions()[at] = cloud.positions()[grid.points[grid.leaf_begin[i] + k]];
          out.normals()[at] = normal;
          out.features()[at] = Feature::kFlat;
        }
        continue;
      }
      assert(s.geometry != kNone);
      std::span<const Vec3f> points = LeafPoints(cloud, leaves[i]);
      if (!merges.Of(i).empty()) {
        gathered.assign(points.begin(), points.end());
        for (uint32_t m : merges.Of(i)) {
          const auto extra = LeafPoints(cloud, leaves[m]);
          gathered.insert(gathered.end(), extra.begin(), extra.end());
        }
        points = gathered;
      }
      chosen.Clear();
      SelectLeafPoints(points, table.geometries[s.geometry], keep[i], signs[i], chosen);
      for (size_t k = 0; k < chosen.size(); ++k) {
        const size_t at = offsets[i] + k;
        out.positions()[at] = chosen.positions()[k];
        out.normals()[at] = chosen.normals()[k].normalized();
        out.features()[at] = chosen.features()[k];
      }
    }
  });
  return out;
}

uint64_t RequestedPoints(const SimplifyOptions& options, uint64_t input, SimplifyStats& stats) {
  const uint64_t wanted = options.target_points
                              ? *options.target_points
                              : static_cast<uint64_t>(std::llround(options.rate * input));
  if (wanted > input) {
    stats.target_reached = false;
    stats.shortfall = "asked for " + std::to_string(wanted) + " points but the cloud has only " +
                      std::to_string(input);
    return input;
  }
  if (wanted == 0) {
    stats.target_reached = false;
    stats.shortfall = "the request rounds to 0 points; keeping 1";
    return 1;
  }
  return wanted;
}

void CountStats(const Octree& octree, const LeafTable& table, const PointBatch& out,
                SimplifyStats& stats) {
  stats.leaves = octree.leaves().size();
  for (const LeafSummary& s : table.summaries) {
    ++stats.leaves_by_class[static_cast<int>(s.leaf_class)];
    ++stats.leaves_by_rule[static_cast<int>(s.rule)];
    if (s.leaf_class == LeafClass::kSpecial) ++stats.special_acting_as[static_cast<int>(s.acts_as)];
    if (s.merged_into != kNone) ++stats.special_merged;
  }
  for (Feature f : out.features()) ++stats.points_by_feature[static_cast<int>(f)];
}

}  // namespace

Status ValidateSimplifyOptions(const SimplifyOptions& options) {
  if (!options.target_points && !(options.rate > 0 && options.rate <= 1)) {
    return InvalidArgumentError("rate " + std::to_string(options.rate) +
                                " is outside (0, 1]: it is output points / input points");
  }
  if (options.target_points && *options.target_points == 0) {
    return InvalidArgumentError("target points must be at least 1");
  }
  PCM_RETURN_IF_ERROR(ValidateOctreeOptions(options.octree));
  return ValidateClassifyOptions(options.classify);
}

LeafClasses ClassifyLeaves(const PointBatch& cloud, const Octree& octree,
                           const SimplifyOptions& options) {
  const LeafTable table = ClassifyAllLeaves(AnalysisInputs{cloud, octree, options}, nullptr);
  LeafClasses classes;
  for (const LeafSummary& s : table.summaries) {
    classes.own.push_back(s.leaf_class);
    classes.acts_as.push_back(s.acts_as);
  }
  return classes;
}

Result<SimplifyResult> Simplify(PointBatch cloud, const SimplifyOptions& options,
                                const JobContext& context) {
  PCM_RETURN_IF_ERROR(ValidateSimplifyOptions(options));
  if (cloud.empty()) return InvalidArgumentError("the cloud has no points");
  if (cloud.size() >= std::numeric_limits<uint32_t>::max()) {
    return ResourceExhaustedError("a single tile holds at most 2^32 - 1 points");
  }
  SimplifyResult result;
  SimplifyStats& stats = result.stats;
  stats.input_points = cloud.size();
  stats.requested_rate = options.target_points
                             ? static_cast<double>(*options.target_points) / cloud.size()
                             : options.rate;
  stats.requested_points = RequestedPoints(options, cloud.size(), stats);

  auto start = Clock::now();
  context.Report(Phase::kBuild, 0, cloud.size());
  const Octree octree = Octree::Build(cloud, options.octree);
  stats.seconds_build = SecondsSince(start);
  if (context.IsCancelled()) return CancelledError("simplify cancelled while building the octree");

  start = Clock::now();
  context.Report(Phase::kAnalyze, 0, octree.leaves().size());
  const AnalysisInputs inputs{cloud, octree, options};
  std::vector<int8_t> signs;
  LeafTable table = ClassifyAllLeaves(inputs, &signs);
  std::vector<Vec3f>().swap(table.centroids);
  std::vector<float>().swap(table.top_z);
  stats.seconds_analyze = SecondsSince(start);
  if (context.IsCancelled()) return CancelledError("simplify cancelled while analysing leaves");

  start = Clock::now();
  context.Report(Phase::kSelect, 0, stats.requested_points);
  const MergeLists merges = BuildMergeLists(table);
  std::vector<uint32_t> keep =
      AllocateBudget(MakeBudgets(octree, table, merges, options.keep), stats.requested_points);
  // Flat leaves' points are taken together on a grid, as many as their budgets add up to.
  const std::vector<uint8_t> density = FlatGridDensity(table);
  uint64_t flat_budget = 0;
  for (size_t i = 0; i < keep.size(); ++i) flat_budget += density[i] ? keep[i] : 0;
  GridSelection grid;
  grid.points =
      SelectOnGrid(cloud.positions(), octree.leaves(), density, octree.root(), flat_budget);
  grid.leaf_begin = GridRanges(octree.leaves(), grid.points);
  for (size_t i = 0; i < keep.size(); ++i) {
    if (density[i]) keep[i] = grid.CountIn(i);
  }
  result.points = SelectPoints(inputs, table, merges, keep, signs, grid);
  stats.seconds_select = SecondsSince(start);

  stats.output_points = result.points.size();
  stats.achieved_rate = static_cast<double>(stats.output_points) / stats.input_points;
  CountStats(octree, table, result.points, stats);
  return result;
}

}  // namespace pcm
