#include "tests/bench/sampled_input.h"

#include <unistd.h>

#include <algorithm>
#include <system_error>

#include "core/io/point_file.h"
#include "core/sampling/surface_sampler.h"

namespace pcm::bench {

namespace {

constexpr uint64_t kSeed = 7;
// The header comment that marks a file as this bench's sample (with the seed it was drawn with).
constexpr const char* kTag = "pcm bench sample of bunny.off, seed 7";

// Whether `path` is a complete sample of `points` points. The writer renames its file into place
// only on Commit, so a file under this name was written whole; the size check catches a file
// replaced by hand.
bool IsCachedSample(const std::string& path, uint64_t points) {
  std::error_code error;
  const uintmax_t bytes = std::filesystem::file_size(path, error);
  if (error || bytes < 12 * points) return false;
  auto source = OpenPointFile(path, ReadOptions{.read_normals = false});
  if (!source.ok()) return false;
  const CloudInfo& info = (*source)->info();
  const auto& comments = info.comments;
  return info.point_count == points &&
         std::find(comments.begin(), comments.end(), kTag) != comments.end();
}

Status SampleTo(const TriangleMesh& mesh, uint64_t points, const std::string& path) {
  PCM_ASSIGN_OR_RETURN(auto source, OpenSurfaceSampler(mesh, points, kSeed));
  PCM_ASSIGN_OR_RETURN(auto sink, OpenPlyWriter(path, PlyWriteOptions{{.normals = false}, {kTag}}));
  while (true) {
    PCM_ASSIGN_OR_RETURN(PointBatch chunk, source->Next());
    if (chunk.empty()) break;
    PointBatch positions;
    positions.AppendAll(chunk);
    PCM_RETURN_IF_ERROR(sink->Write(positions));
  }
  return sink->Commit();
}

}  // namespace

std::filesystem::path InputCacheDir() {
  return std::filesystem::temp_directory_path() / "pcm-bench-inputs";
}

Result<std::string> SampledBunny(const TriangleMesh& mesh, uint64_t points,
                                 const std::filesystem::path& dir) {
  const std::string path = (dir / ("bunny-" + std::to_string(points) + ".ply")).string();
  if (!IsCachedSample(path, points)) {
    std::error_code error;
    std::filesystem::create_directories(dir, error);
    if (error) return NotFoundError(dir.string() + ": cannot create it: " + error.message());
    PCM_RETURN_IF_ERROR(SampleTo(mesh, points, path).WithContext("sampling " + path));
  }
  ::sync();  // so that writing the sample back to disk does not overlap the runs
  return path;
}

}  // namespace pcm::bench
