#include "tests/support/models.h"

#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "tests/support/test_support.h"

namespace pcm::testing {

SampledModel SampleModel(const std::string& name, size_t count, uint64_t seed) {
  SampledModel model;
  auto mesh = ReadMesh(DataPath(name));
  if (!mesh.ok()) throw std::runtime_error(mesh.status().ToString());
  model.mesh = std::move(*mesh);
  auto sampler = SurfaceSampler::Create(model.mesh, seed);
  if (!sampler.ok()) throw std::runtime_error(sampler.status().ToString());
  model.samples = sampler->Next(count);
  return model;
}

std::vector<Segment> SharpEdges(const TriangleMesh& mesh, double degrees) {
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> faces_of_edge;
  for (uint32_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = mesh.faces[f][k], b = mesh.faces[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      faces_of_edge[{a, b}].push_back(f);
    }
  }
  auto normal = [&](uint32_t f) {
    const auto& v = mesh.faces[f];
    return Vec3f((mesh.vertices[v[1]] - mesh.vertices[v[0]])
                     .cross(mesh.vertices[v[2]] - mesh.vertices[v[0]])
                     .normalized());
  };
  const float limit = static_cast<float>(std::cos(degrees * std::numbers::pi / 180));
  std::vector<Segment> sharp;
  for (const auto& [edge, faces] : faces_of_edge) {
    if (faces.size() != 2) continue;
    if (normal(faces[0]).dot(normal(faces[1])) < limit) {
      sharp.push_back({mesh.vertices[edge.first], mesh.vertices[edge.second]});
    }
  }
  return sharp;
}

std::vector<Vec3f> SampleSegments(const std::vector<Segment>& segments, float spacing) {
  std::vector<Vec3f> out;
  for (const Segment& s : segments) {
    const int steps = std::max(1, static_cast<int>(std::ceil((s.b - s.a).norm() / spacing)));
    for (int i = 0; i <= steps; ++i) out.push_back(s.a + (s.b - s.a) * (float(i) / steps));
  }
  return out;
}

}  // namespace pcm::testing
