#include "core/sampling/surface_sampler.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "core/base/point_limits.h"

namespace pcm {

Result<SurfaceSampler> SurfaceSampler::Create(const TriangleMesh& mesh, uint64_t seed) {
  std::vector<double> cumulative(mesh.faces.size());
  double total = 0;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (uint32_t v : mesh.faces[f]) {
      if (v >= mesh.vertices.size()) {
        return InvalidArgumentError("face " + std::to_string(f) + " uses vertex " +
                                    std::to_string(v) + " of " +
                                    std::to_string(mesh.vertices.size()));
      }
    }
    const Vec3d a = mesh.vertices[mesh.faces[f][0]].cast<double>();
    const Vec3d b = mesh.vertices[mesh.faces[f][1]].cast<double>();
    const Vec3d c = mesh.vertices[mesh.faces[f][2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[f] = total;
  }
  if (!(total > 0)) return InvalidArgumentError("the mesh has no face of positive area");
  return SurfaceSampler(mesh, std::move(cumulative), seed);
}

SurfaceSampler::SurfaceSampler(const TriangleMesh& mesh, std::vector<double> cumulative_area,
                               uint64_t seed)
    : mesh_(&mesh), cumulative_area_(std::move(cumulative_area)), rng_(seed) {
  face_normals_.reserve(mesh.faces.size());
  for (const auto& face : mesh.faces) {
    const Vec3f& a = mesh.vertices[face[0]];
    Vec3f n = (mesh.vertices[face[1]] - a).cross(mesh.vertices[face[2]] - a);
    const float length = n.norm();
    face_normals_.push_back(length > 0 ? Vec3f(n / length) : Vec3f::UnitZ());
  }
}

SurfaceSamples SurfaceSampler::Next(size_t count) {
  SurfaceSamples out;
  out.points.Reserve(count);
  out.faces.reserve(count);
  const double total = cumulative_area_.back();
  for (size_t i = 0; i < count; ++i) {
    const double r = rng_.Uniform() * total;
    const auto it = std::upper_bound(cumulative_area_.begin(), cumulative_area_.end(), r);
    const size_t f = std::min<size_t>(it - cumulative_area_.begin(), cumulative_area_.size() - 1);
    // Uniform barycentric coordinates: sqrt trick (Osada et al. 2002).
    const double s = std::sqrt(rng_.Uniform());
    const double t = rng_.Uniform();
    const auto& face = mesh_->faces[f];
    const Vec3d a = mesh_->vertices[face[0]].cast<double>();
    const Vec3d b = mesh_->vertices[face[1]].cast<double>();
    const Vec3d c = mesh_->vertices[face[2]].cast<double>();
    const Vec3d p = (1 - s) * a + s * (1 - t) * b + s * t * c;
    out.points.Append(p.cast<float>(), face_normals_[f]);
    out.faces.push_back(static_cast<uint32_t>(f));
  }
  return out;
}

namespace {

class SamplerSource final : public PointSource {
 public:
  SamplerSource(SurfaceSampler sampler, uint64_t count, size_t chunk_points)
      : sampler_(std::move(sampler)), remaining_(count), chunk_points_(chunk_points) {
    info_.format = "surface samples";
    info_.attributes = Attributes{.normals = true};
    info_.point_count = count;
  }

  const CloudInfo& info() const override { return info_; }

  Result<PointBatch> Next() override {
    const size_t n = static_cast<size_t>(std::min<uint64_t>(remaining_, chunk_points_));
    remaining_ -= n;
    return std::move(sampler_.Next(n).points);
  }

 private:
  SurfaceSampler sampler_;
  uint64_t remaining_;
  size_t chunk_points_;
  CloudInfo info_;
};

}  // namespace

Result<std::unique_ptr<PointSource>> OpenSurfaceSampler(const TriangleMesh& mesh, uint64_t count,
                                                        uint64_t seed, size_t chunk_points) {
  if (count == 0) return InvalidArgumentError("the number of points to sample must be positive");
  if (count > kMaxCloudPoints) {
    return InvalidArgumentError("the number of points to sample, " + std::to_string(count) +
                                ", is above the most a cloud may hold (" +
                                std::to_string(kMaxCloudPoints) + ")");
  }
  if (chunk_points == 0) return InvalidArgumentError("chunk_points must be positive");
  PCM_ASSIGN_OR_RETURN(SurfaceSampler sampler, SurfaceSampler::Create(mesh, seed));
  return std::unique_ptr<PointSource>(
      std::make_unique<SamplerSource>(std::move(sampler), count, chunk_points));
}

}  // namespace pcm
