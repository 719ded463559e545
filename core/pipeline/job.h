// What every job's entry point shares (docs/architecture.md "One job, end to end").
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/base/status.h"
#include "core/io/point_stream.h"

namespace pcm {

// What a job tells its output before the first point.
struct OutputHeader {
  // Header comments: the original point count and options, so that a later job can read them.
  std::vector<std::string> comments;
  // The origin the output's positions are offsets from: the input's (CloudInfo::origin).
  Vec3d origin = Vec3d::Zero();
};

// Opens the job's output once the job knows its header.
using SinkFactory = std::function<Result<std::unique_ptr<PointSink>>(const OutputHeader& header)>;

// The value of the header comment "pcm KEY VALUE" among `comments`, if present.
std::optional<std::string> HeaderValue(const std::vector<std::string>& comments,
                                       const std::string& key);

}  // namespace pcm
