#include "tests/bench/codec_inputs.h"

#include <unistd.h>

#include <system_error>

#include "core/io/point_file.h"
#include "tests/bench/pcm_cli.h"
#include "tests/bench/sampled_input.h"

namespace pcm::bench {

namespace {

std::string DataFile(const std::string& name) {
  return std::string(PCM_TEST_DATA_DIR) + "/" + name;
}

Status Make(const std::string& model, uint64_t points, const std::string& path,
            const std::filesystem::path& work_dir) {
  const std::string count = std::to_string(points);
  if (model != "kitten") {
    return RunPcm({"sample", DataFile(model + ".off"), path, "--points", count, "--seed", "1"},
                  work_dir)
        .status();
  }
  const std::string oriented = (work_dir / "kitten-oriented.ply").string();
  PCM_RETURN_IF_ERROR(
      RunPcm({"simplify", DataFile("kitten.xyz"), oriented, "--rate", "1"}, work_dir).status());
  const Status refined =
      RunPcm({"refine", oriented, path, "--target-points", count}, work_dir).status();
  std::filesystem::remove(oriented);
  return refined;
}

}  // namespace

Result<CodecInput> MakeCodecInput(const std::string& model, uint64_t points,
                                  const std::filesystem::path& work_dir) {
  const std::filesystem::path dir = InputCacheDir();
  const std::string path =
      (dir / ("codec-" + model + "-" + std::to_string(points) + ".ply")).string();
  if (!std::filesystem::exists(path)) {
    std::error_code error;
    std::filesystem::create_directories(dir, error);
    if (error) return NotFoundError(dir.string() + ": cannot create it: " + error.message());
    PCM_RETURN_IF_ERROR(Make(model, points, path, work_dir).WithContext("making " + path));
    ::sync();  // so that writing the input back to disk does not overlap the timed runs
  }
  PCM_ASSIGN_OR_RETURN(auto source, OpenPointFile(path));
  const CloudInfo& info = source->info();
  return CodecInput{.model = model,
                    .path = path,
                    .points = info.point_count.value_or(0),
                    .has_normals = info.attributes.normals};
}

}  // namespace pcm::bench
