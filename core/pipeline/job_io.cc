#include "core/pipeline/job_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <span>

namespace pcm::pipeline_internal {
namespace {

constexpr size_t kWriteChunkPoints = 64 * 1024;

}  // namespace

Result<PointBatch> ReadAll(PointSource& source, Attributes attributes, const JobContext& context) {
  PointBatch cloud(attributes);
  const uint64_t total = source.info().point_count.value_or(0);
  // Capped: a declared count is not trusted with an allocation beyond 16 Mi points.
  cloud.Reserve(static_cast<size_t>(std::min<uint64_t>(total, uint64_t{1} << 24)));
  uint64_t chunks = 0;
  while (true) {
    PCM_ASSIGN_OR_RETURN(PointBatch chunk, source.Next());
    if (chunk.empty()) break;
    cloud.PrefaultAppend(chunk.size());
    cloud.AppendAll(chunk);
    if (context.IsCancelled()) return CancelledError("job cancelled while reading its input");
    if (++chunks % 16 == 0) context.Report(Phase::kRead, cloud.size(), total);
  }
  context.Report(Phase::kRead, cloud.size(), total);
  return cloud;
}

Result<PointBatch> UnitNormalCheck::Next() {
  PCM_ASSIGN_OR_RETURN(PointBatch chunk, source_.Next());
  if (!chunk.attributes().normals) return chunk;
  const std::span<const Vec3f> normals = chunk.normals();
  for (size_t i = 0; i < normals.size(); ++i) {
    const float length = normals[i].norm();
    if (std::abs(length - 1) <= tolerance_) [[likely]]
      continue;
    char text[160];
    std::snprintf(text, sizeof text, "normal (%.9g, %.9g, %.9g) has length %.9g", normals[i].x(),
                  normals[i].y(), normals[i].z(), length);
    return InvalidArgumentError("point index " + std::to_string(points_ + i) + ": " + text +
                                ": refine needs unit normals (lengths within " +
                                std::to_string(int(std::lround(tolerance_ * 100))) +
                                " % of 1 are renormalised)");
  }
  points_ += chunk.size();
  return chunk;
}

Status WriteChunks(const PointBatch& points, PointSink& sink, const JobContext& context) {
  PointBatch chunk(points.attributes());
  chunk.Reserve(std::min(points.size(), kWriteChunkPoints));
  chunk.PrefaultAppend(kWriteChunkPoints);
  for (size_t begin = 0; begin < points.size(); begin += kWriteChunkPoints) {
    const size_t end = std::min(points.size(), begin + kWriteChunkPoints);
    chunk.Clear();
    for (size_t i = begin; i < end; ++i) chunk.AppendFrom(points, i);
    PCM_RETURN_IF_ERROR(sink.Write(chunk));
    if (context.IsCancelled()) return CancelledError("job cancelled while writing its output");
    context.Report(Phase::kWrite, end, points.size());
  }
  return Status::Ok();
}

Status WriteAll(const PointBatch& points, PointSink& sink, const JobContext& context) {
  PCM_RETURN_IF_ERROR(WriteChunks(points, sink, context));
  return sink.Commit();
}

std::string FormatDouble(double v) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, v);
  return std::string(text, result.ptr);
}

}  // namespace pcm::pipeline_internal
