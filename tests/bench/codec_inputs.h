// The codec benchmark's dense inputs, made with `pcm` as a user would and kept in InputCacheDir()
// (sampled_input.h) between runs:
//   bunny, fandisk: `pcm sample tests/data/MODEL.off X.ply --points N --seed 1` (x y z);
//   kitten (5,210 points with normals): `pcm simplify kitten.xyz k1.ply --rate 1` (oriented
//     normals and feature tags), then `pcm refine k1.ply X.ply --target-points N`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/base/status.h"

namespace pcm::bench {

inline constexpr const char* kCodecModels[] = {"bunny", "fandisk", "kitten"};

struct CodecInput {
  std::string model;    // "bunny", "fandisk" or "kitten"
  std::string path;     // binary PLY in InputCacheDir()
  uint64_t points = 0;  // as its header declares
  bool has_normals = false;
};

// The input of `model` with `points` points: codec-<model>-<points>.ply in InputCacheDir(),
// made when missing (pcm writes a temporary file and renames it into place when complete, so a
// file under this name is whole). Intermediate files go to `work_dir`. Syncs the file system
// after making one, so that writing it back does not overlap timed runs. Errors name the step.
Result<CodecInput> MakeCodecInput(const std::string& model, uint64_t points,
                                  const std::filesystem::path& work_dir);

}  // namespace pcm::bench
