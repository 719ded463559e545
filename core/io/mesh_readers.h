// Private to core/io: the two mesh formats behind ReadMesh, each reading from the first byte.
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/status.h"
#include "core/io/file_reader.h"
#include "core/io/mesh_file.h"

namespace pcm::io_internal {

Result<TriangleMesh> ReadOffMesh(FileReader& file);
Result<TriangleMesh> ReadPlyMesh(FileReader& file);

// Appends the fan triangulation of `polygon` (>= 3 vertices) to faces.
void AppendFan(const std::vector<uint32_t>& polygon, std::vector<std::array<uint32_t, 3>>& faces);

}  // namespace pcm::io_internal
