// Whether the disks can hold what a job will write, checked before it starts rather than found
// when a disk fills: the output file, and the job's own files in the work dir.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/base/status.h"

namespace pcm::client {

// Bytes a point takes in binary PLY at the least (float positions; double ones take more):
// positions and normals (`pcm sample`), and with the feature tag (simplify and refine).
inline constexpr uint64_t kPlyPointBytes = 24;
inline constexpr uint64_t kPlyTaggedPointBytes = 25;

// Bytes that will be written under `dir` at once: `what` names them in a refusal, e.g.
// "out.ply: the output of 4000000 points".
struct SpaceNeed {
  std::filesystem::path dir;
  uint64_t bytes = 0;
  std::string what;
};

// OK unless a file system cannot hold what `needs` put on it (needs on one file system are added
// up): RESOURCE_EXHAUSTED naming each need, the bytes needed and the bytes free. A directory whose
// file system cannot be queried is not checked (the job then reports what it meets).
Status CheckFreeSpace(const std::vector<SpaceNeed>& needs);

}  // namespace pcm::client
