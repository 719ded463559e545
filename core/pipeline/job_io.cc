#include "core/pipeline/job_io.h"

#include <algorithm>
#include <charconv>

namespace pcm::pipeline_internal {
namespace {

constexpr size_t kWriteChunkPoints = 64 * 1024;

}  // namespace

Result<PointBatch> ReadAll(PointSource& source, Attributes attributes, const JobContext& context) {
  PointBatch cloud(attributes);
  const uint64_t total = source.info().point_count.value_or(0);
  if (total > 0) cloud.Reserve(total);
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
