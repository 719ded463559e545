// Private to core/io: the OFF header and vertex lines, shared by the point reader and ReadMesh.
#pragma once

#include <cstdint>

#include "core/base/status.h"
#include "core/geometry/point_batch.h"
#include "core/io/file_reader.h"

namespace pcm::io_internal {

struct OffHeader {
  bool normals = false;  // "NOFF": vertex lines are x y z nx ny nz
  uint64_t vertex_count = 0;
  uint64_t face_count = 0;
};

// Reads the "OFF" (or "NOFF") magic and the "nV nF nE" counts line, which may follow the magic
// on the same line. Blank lines and '#' comments are skipped. Errors: bad magic, malformed counts.
Result<OffHeader> ReadOffHeader(FileReader& file);

// Refuses counts that a file of known size cannot hold, before anything is allocated for them:
// each vertex line (and, when `with_faces`, each face line) takes at least 2 bytes ("0\n").
// Errors name the counts line, the count and the byte the file ends at. REQUIRES: the file is
// just past the counts line. Files of unknown size (pipes) pass.
Status CheckOffBodySize(const FileReader& file, const OffHeader& header, bool with_faces);

struct OffVertex {
  Vec3f position;
  Vec3f normal = Vec3f::Zero();  // zero unless header.normals
};

// Reads vertex `index` (0-based) from the next content line. Errors name the line: the file ends
// early (truncated: "after K of N"), non-numeric values, a wrong value count, non-finite
// coordinates.
Result<OffVertex> ReadOffVertex(FileReader& file, const OffHeader& header, uint64_t index);

// The next line that is not blank or a comment, with any "# ..." tail removed; nullopt at the end.
Result<std::optional<std::string_view>> NextOffLine(FileReader& file);

}  // namespace pcm::io_internal
