#include "server/wire.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>
#include <string>

#include <fmt/format.h>

namespace pcm::wire {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the wire carries little-endian floats; a big-endian host needs byte swaps here");
static_assert(sizeof(Vec3f) == kPositionStride, "Vec3f must be three packed floats");

template <typename T>
void PutPlane(std::span<const T> values, size_t begin, size_t end, std::string* out) {
  out->assign(reinterpret_cast<const char*>(values.data() + begin), (end - begin) * sizeof(T));
}

std::string ChunkName(const ChunkPosition& at) {
  return fmt::format("chunk {} (after {} points)", at.chunk_index, at.first_point);
}

Status CheckPlane(const std::string& bytes, const char* plane, size_t stride, bool declared,
                  size_t expected_points, const ChunkPosition& at) {
  if (!declared) {
    if (bytes.empty()) return Status::Ok();
    return InvalidArgumentError(
        fmt::format("{}: {} has {} bytes, but the header's attributes do not declare {}",
                    ChunkName(at), plane, bytes.size(), plane));
  }
  if (bytes.size() % stride != 0) {
    return InvalidArgumentError(
        fmt::format("{}: {} has {} bytes, not a multiple of its {}-byte stride", ChunkName(at),
                    plane, bytes.size(), stride));
  }
  if (bytes.size() / stride != expected_points) {
    return InvalidArgumentError(fmt::format("{}: {} holds {} points, positions hold {}",
                                            ChunkName(at), plane, bytes.size() / stride,
                                            expected_points));
  }
  return Status::Ok();
}

Status CheckFinite(std::span<const Vec3f> values, const char* what, const ChunkPosition& at) {
  static constexpr const char* kAxis[3] = {"x", "y", "z"};
  for (size_t i = 0; i < values.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      const float v = values[i][axis];
      if (!std::isfinite(v)) {
        return InvalidArgumentError(fmt::format(
            "{}: point {} of the stream has {} {} {}", ChunkName(at), at.first_point + i,
            std::isnan(v) ? "a NaN" : "an infinite", what, kAxis[axis]));
      }
    }
  }
  return Status::Ok();
}

}  // namespace

grpc::Status ToGrpcStatus(const Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), status.message());
}

Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return Status::Ok();
  const int code = status.error_code();
  // UNAUTHENTICATED (16) has no core name of its own; keep its text in the message.
  if (code < 0 || code > static_cast<int>(StatusCode::kDataLoss)) {
    return {StatusCode::kUnknown, fmt::format("gRPC status {}: {}", code, status.error_message())};
  }
  return {static_cast<StatusCode>(code), status.error_message()};
}

v1::Attributes ToProto(const Attributes& attributes) {
  v1::Attributes out;
  out.set_normals(attributes.normals);
  out.set_features(attributes.features);
  return out;
}

Attributes FromProto(const v1::Attributes& attributes) {
  return {.normals = attributes.normals(), .features = attributes.features()};
}

void EncodeChunk(const PointBatch& points, size_t begin, size_t end, const Attributes& attributes,
                 v1::PointChunk* chunk) {
  assert(begin <= end && end <= points.size());
  PutPlane(points.positions(), begin, end, chunk->mutable_positions());
  chunk->clear_normals();
  chunk->clear_features();
  if (attributes.normals) PutPlane(points.normals(), begin, end, chunk->mutable_normals());
  if (attributes.features) PutPlane(points.features(), begin, end, chunk->mutable_features());
}

Result<PointBatch> DecodeChunk(const v1::PointChunk& chunk, const Attributes& declared,
                               const Attributes& wanted, const ChunkPosition& position) {
  const std::string& positions = chunk.positions();
  if (positions.size() % kPositionStride != 0) {
    return InvalidArgumentError(fmt::format(
        "{}: positions has {} bytes, not a multiple of its {}-byte stride (x y z float32)",
        ChunkName(position), positions.size(), kPositionStride));
  }
  const size_t n = positions.size() / kPositionStride;
  PCM_RETURN_IF_ERROR(
      CheckPlane(chunk.normals(), "normals", kNormalStride, declared.normals, n, position));
  PCM_RETURN_IF_ERROR(
      CheckPlane(chunk.features(), "features", kFeatureStride, declared.features, n, position));
  const Attributes attributes{.normals = wanted.normals && declared.normals,
                              .features = wanted.features && declared.features};
  PointBatch batch(attributes);
  batch.Resize(n);
  std::memcpy(static_cast<void*>(batch.positions().data()), positions.data(), positions.size());
  PCM_RETURN_IF_ERROR(CheckFinite(batch.positions(), "coordinate", position));
  if (attributes.normals) {
    std::memcpy(static_cast<void*>(batch.normals().data()), chunk.normals().data(),
                chunk.normals().size());
    PCM_RETURN_IF_ERROR(CheckFinite(batch.normals(), "normal", position));
  }
  if (declared.features) {
    const std::string& tags = chunk.features();
    for (size_t i = 0; i < n; ++i) {
      const auto tag = static_cast<uint8_t>(tags[i]);
      if (tag >= kFeatureCount) {
        return InvalidArgumentError(
            fmt::format("{}: point {} of the stream has feature tag {}, allowed 0, 1, 2",
                        ChunkName(position), position.first_point + i, tag));
      }
      if (attributes.features) batch.features()[i] = static_cast<Feature>(tag);
    }
  }
  return batch;
}

Result<SimplifyOptions> FromProto(const v1::SimplifyOptions& in) {
  SimplifyOptions out;
  if (in.has_rate()) out.rate = in.rate();
  if (in.has_target_points()) out.target_points = in.target_points();
  if (in.has_seed()) out.seed = in.seed();
  if (in.has_leaf_capacity()) out.octree.leaf_capacity = in.leaf_capacity();
  ClassifyOptions& c = out.classify;
  if (in.has_flat_max_l0()) c.flat_max_l0 = in.flat_max_l0();
  if (in.has_crease_min_l2()) c.crease_min_l2 = in.crease_min_l2();
  if (in.has_crease_min_ratio()) c.crease_min_ratio = in.crease_min_ratio();
  if (in.has_corner_min_l0()) c.corner_min_l0 = in.corner_min_l0();
  if (in.has_special_below()) c.special_below = in.special_below();
  if (in.has_plane_tolerance()) c.plane_tolerance = in.plane_tolerance();
  if (in.has_use_plane_fit()) c.use_plane_fit = in.use_plane_fit();
  PCM_RETURN_IF_ERROR(ValidateSimplifyOptions(out).WithContext("header: simplify options"));
  return out;
}

v1::SimplifyOptions ToProto(const SimplifyOptions& in) {
  v1::SimplifyOptions out;
  out.set_rate(in.rate);
  if (in.target_points) out.set_target_points(*in.target_points);
  out.set_seed(in.seed);
  out.set_leaf_capacity(in.octree.leaf_capacity);
  const ClassifyOptions& c = in.classify;
  out.set_flat_max_l0(c.flat_max_l0);
  out.set_crease_min_l2(c.crease_min_l2);
  out.set_crease_min_ratio(c.crease_min_ratio);
  out.set_corner_min_l0(c.corner_min_l0);
  out.set_special_below(c.special_below);
  out.set_plane_tolerance(c.plane_tolerance);
  out.set_use_plane_fit(c.use_plane_fit);
  return out;
}

namespace {

v1::LeafCounts ToLeafCounts(const std::array<uint64_t, kLeafClassCount>& a) {
  v1::LeafCounts out;
  out.set_flat(a[0]);
  out.set_crease(a[1]);
  out.set_corner(a[2]);
  out.set_special(a[3]);
  return out;
}

std::array<uint64_t, kLeafClassCount> FromLeafCounts(const v1::LeafCounts& c) {
  return {c.flat(), c.crease(), c.corner(), c.special()};
}

}  // namespace

v1::SimplifySummary ToProto(const SimplifyJobSummary& summary) {
  static_assert(kLeafClassCount == 4 && kClassRuleCount == 6 && kFeatureCount == 3,
                "the wire summary names every class, rule and feature");
  const SimplifyStats& s = summary.stats;
  v1::SimplifySummary out;
  out.set_input_format(summary.input_format);
  out.set_input_points(s.input_points);
  out.set_requested_points(s.requested_points);
  out.set_output_points(s.output_points);
  out.set_requested_rate(s.requested_rate);
  out.set_achieved_rate(s.achieved_rate);
  out.set_target_reached(s.target_reached);
  out.set_shortfall(s.shortfall);
  out.set_leaves(s.leaves);
  *out.mutable_leaves_by_class() = ToLeafCounts(s.leaves_by_class);
  v1::RuleCounts* rules = out.mutable_leaves_by_rule();
  rules->set_corner_threshold(s.leaves_by_rule[static_cast<int>(ClassRule::kCornerThreshold)]);
  rules->set_crease_threshold(s.leaves_by_rule[static_cast<int>(ClassRule::kCreaseThreshold)]);
  rules->set_flat_threshold(s.leaves_by_rule[static_cast<int>(ClassRule::kFlatThreshold)]);
  rules->set_nearest(s.leaves_by_rule[static_cast<int>(ClassRule::kNearest)]);
  rules->set_plane_fit(s.leaves_by_rule[static_cast<int>(ClassRule::kPlaneFit)]);
  rules->set_special(s.leaves_by_rule[static_cast<int>(ClassRule::kSpecial)]);
  *out.mutable_special_acting_as() = ToLeafCounts(s.special_acting_as);
  out.set_special_merged(s.special_merged);
  v1::FeatureCounts* tags = out.mutable_points_by_feature();
  tags->set_flat(s.points_by_feature[0]);
  tags->set_crease(s.points_by_feature[1]);
  tags->set_corner(s.points_by_feature[2]);
  v1::SimplifyTimings* t = out.mutable_seconds();
  t->set_read(summary.seconds_read);
  t->set_octree(s.seconds_build);
  t->set_analyze(s.seconds_analyze);
  t->set_select(s.seconds_select);
  t->set_write(summary.seconds_write);
  t->set_total(summary.seconds_total);
  t->set_first_output(summary.seconds_first_output);
  out.set_tiles(summary.tiles);
  out.set_peak_disk_bytes(summary.peak_disk_bytes);
  out.set_outliers(summary.outliers);
  return out;
}

SimplifyJobSummary FromProto(const v1::SimplifySummary& in) {
  SimplifyJobSummary out;
  SimplifyStats& s = out.stats;
  out.input_format = in.input_format();
  s.input_points = in.input_points();
  s.requested_points = in.requested_points();
  s.output_points = in.output_points();
  s.requested_rate = in.requested_rate();
  s.achieved_rate = in.achieved_rate();
  s.target_reached = in.target_reached();
  s.shortfall = in.shortfall();
  s.leaves = in.leaves();
  s.leaves_by_class = FromLeafCounts(in.leaves_by_class());
  const v1::RuleCounts& r = in.leaves_by_rule();
  s.leaves_by_rule = {r.corner_threshold(), r.crease_threshold(), r.flat_threshold(),
                      r.nearest(),          r.plane_fit(),        r.special()};
  s.special_acting_as = FromLeafCounts(in.special_acting_as());
  s.special_merged = in.special_merged();
  const v1::FeatureCounts& f = in.points_by_feature();
  s.points_by_feature = {f.flat(), f.crease(), f.corner()};
  const v1::SimplifyTimings& t = in.seconds();
  out.seconds_read = t.read();
  s.seconds_build = t.octree();
  s.seconds_analyze = t.analyze();
  s.seconds_select = t.select();
  out.seconds_write = t.write();
  out.seconds_total = t.total();
  out.seconds_first_output = t.first_output();
  out.tiles = std::max<uint64_t>(1, in.tiles());
  out.peak_disk_bytes = in.peak_disk_bytes();
  out.outliers = in.outliers();
  return out;
}

Result<RefineOptions> FromProto(const v1::RefineOptions& in) {
  RefineOptions out;
  if (in.has_factor()) out.factor = in.factor();
  if (in.has_target_points()) out.target_points = in.target_points();
  if (in.has_rate()) out.rate = in.rate();
  if (in.has_original_points()) out.original_points = in.original_points();
  if (in.has_leaf_capacity()) out.leaf_capacity = in.leaf_capacity();
  if (in.has_max_rounds()) out.max_rounds = in.max_rounds();
  PCM_RETURN_IF_ERROR(ValidateRefineOptions(out).WithContext("header: refine options"));
  return out;
}

v1::RefineOptions ToProto(const RefineOptions& in) {
  v1::RefineOptions out;
  if (in.factor) out.set_factor(*in.factor);
  if (in.target_points) out.set_target_points(*in.target_points);
  if (in.rate) out.set_rate(*in.rate);
  if (in.original_points) out.set_original_points(*in.original_points);
  out.set_leaf_capacity(in.leaf_capacity);
  out.set_max_rounds(in.max_rounds);
  return out;
}

v1::Vec3d ToProto(const Vec3d& v) {
  v1::Vec3d out;
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
  return out;
}

Vec3d FromProto(const v1::Vec3d& v) { return Vec3d(v.x(), v.y(), v.z()); }

v1::RefineSummary ToProto(const RefineJobSummary& summary) {
  const RefineStats& s = summary.stats;
  v1::RefineSummary out;
  out.set_input_format(summary.input_format);
  out.set_input_points(s.input_points);
  out.set_target_points(s.target_points);
  out.set_output_points(s.output_points);
  out.set_target_reached(s.target_reached);
  out.set_shortfall(s.shortfall);
  for (const RefineRound& r : s.rounds) {
    v1::RefineRound* round = out.add_rounds();
    round->set_points_before(r.points_before);
    round->set_candidates(r.candidates);
    round->set_added(r.added);
  }
  v1::FeatureCounts* added = out.mutable_added_by_feature();
  added->set_flat(s.added_by_feature[0]);
  added->set_crease(s.added_by_feature[1]);
  added->set_corner(s.added_by_feature[2]);
  *out.mutable_input_extent() = ToProto(s.input_extent);
  *out.mutable_output_extent() = ToProto(s.output_extent);
  out.set_extent_change(s.extent_change);
  out.set_mean_projection(s.mean_projection);
  v1::RefineTimings* t = out.mutable_seconds();
  t->set_read(summary.seconds_read);
  t->set_refine(s.seconds);
  t->set_write(summary.seconds_write);
  t->set_total(summary.seconds_total);
  out.set_tiles(summary.tiles);
  out.set_peak_disk_bytes(summary.peak_disk_bytes);
  out.set_outliers(summary.outliers);
  return out;
}

RefineJobSummary FromProto(const v1::RefineSummary& in) {
  RefineJobSummary out;
  RefineStats& s = out.stats;
  out.input_format = in.input_format();
  s.input_points = in.input_points();
  s.target_points = in.target_points();
  s.output_points = in.output_points();
  s.target_reached = in.target_reached();
  s.shortfall = in.shortfall();
  for (const v1::RefineRound& r : in.rounds()) {
    s.rounds.push_back({r.points_before(), r.candidates(), r.added()});
  }
  const v1::FeatureCounts& f = in.added_by_feature();
  s.added_by_feature = {f.flat(), f.crease(), f.corner()};
  s.input_extent = FromProto(in.input_extent());
  s.output_extent = FromProto(in.output_extent());
  s.extent_change = in.extent_change();
  s.mean_projection = in.mean_projection();
  out.seconds_read = in.seconds().read();
  s.seconds = in.seconds().refine();
  out.seconds_write = in.seconds().write();
  out.seconds_total = in.seconds().total();
  out.tiles = std::max<uint64_t>(1, in.tiles());
  out.peak_disk_bytes = in.peak_disk_bytes();
  out.outliers = in.outliers();
  return out;
}

v1::Progress ToProto(const Progress& progress) {
  v1::Progress out;
  out.set_phase(static_cast<v1::Phase>(progress.phase));
  out.set_done(progress.done);
  out.set_total(progress.total);
  return out;
}

Progress FromProto(const v1::Progress& progress) {
  const int phase =
      std::clamp(static_cast<int>(progress.phase()), 0, static_cast<int>(Phase::kDistribute));
  return {static_cast<Phase>(phase), progress.done(), progress.total()};
}

}  // namespace pcm::wire
