// What the pipeline tests share about a job's files: where its output goes and what it leaves.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/base/status.h"
#include "core/io/point_file.h"
#include "core/pipeline/job.h"

namespace pcm::testing {

// The entries of `dir` (a job's work directory must leave none).
inline size_t EntriesIn(const std::filesystem::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

// A binary PLY at `path` with normals and feature tags, as pcm simplify and refine write.
inline SinkFactory PlySink(const std::string& path) {
  return [path](const OutputHeader& header) {
    return OpenPlyWriter(
        path, PlyWriteOptions{{.normals = true, .features = true}, header.comments, header.origin});
  };
}

// Expects a job that ended with `code` and left nothing behind: no entry in its work directory,
// no output; with a full disk, the message names the work directory. `what` names the case.
inline void ExpectEndedCleanly(const Status& status, StatusCode code,
                               const std::filesystem::path& work, const std::string& output,
                               const std::string& what) {
  ASSERT_FALSE(status.ok()) << what;
  EXPECT_EQ(status.code(), code) << what << ": " << status.ToString();
  if (code == StatusCode::kResourceExhausted) {
    EXPECT_NE(status.message().find(work.string()), std::string::npos) << status.message();
  }
  EXPECT_EQ(EntriesIn(work), 0u) << what;
  EXPECT_FALSE(std::filesystem::exists(output)) << what << ": nothing committed";
}

}  // namespace pcm::testing
