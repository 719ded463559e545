// Triangle meshes, for sampling dense clouds from real models.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"

namespace pcm {

struct TriangleMesh {
  std::vector<Vec3f> vertices;
  std::vector<std::array<uint32_t, 3>> faces;  // polygons are fan-triangulated on read
};

// Reads an OFF file or a PLY with a `face` element (list of vertex indices). Errors name the
// file and line/byte offset: bad magic, wrong counts, indices out of range, no faces.
Result<TriangleMesh> ReadMesh(const std::string& path);

}  // namespace pcm
