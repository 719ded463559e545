#include "tests/soak/hostile_calls.h"

#include <chrono>
#include <cstring>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "server/wire.h"

namespace pcm::soak {
namespace {

using Clock = std::chrono::steady_clock;
using JobStream = grpc::ClientReaderWriter<v1::JobRequest, v1::JobResponse>;

// Hostile streams cut the cloud finer than a good upload, so that there is a middle to stop in.
constexpr size_t kHostileChunkPoints = 4'096;

std::chrono::system_clock::time_point In(double seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(
             std::chrono::duration<double>(seconds));
}

void SleepFor(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

// Uniform in [low, high).
double Between(Rng& rng, double low, double high) { return low + (high - low) * rng.Uniform(); }

v1::JobRequest HeaderOf(const GoodJob& job, uint64_t declared_points) {
  v1::JobRequest request;
  v1::JobHeader* header = request.mutable_header();
  *header->mutable_cloud() = job.cloud;
  header->mutable_cloud()->set_point_count(declared_points);
  if (job.kind == GoodKind::kSimplify) {
    *header->mutable_simplify() = wire::ToProto(job.simplify);
  } else {
    *header->mutable_refine() = wire::ToProto(job.refine);
  }
  return request;
}

std::vector<v1::JobRequest> ChunksOf(const PointBatch& points) {
  std::vector<v1::JobRequest> chunks;
  for (size_t begin = 0; begin < points.size(); begin += kHostileChunkPoints) {
    const size_t end = std::min(points.size(), begin + kHostileChunkPoints);
    wire::EncodeChunk(points, begin, end, points.attributes(),
                      chunks.emplace_back().mutable_chunk());
  }
  return chunks;
}

v1::JobRequest EndMarker() {
  v1::JobRequest request;
  request.mutable_end();
  return request;
}

// The header, the chunks and the end marker, with `kind`'s defect.
std::vector<v1::JobRequest> MalformedStream(HostileKind kind, const GoodJob& job, Rng& rng) {
  std::vector<v1::JobRequest> chunks = ChunksOf(job.points);
  const size_t at = rng.Below(chunks.size());
  uint64_t declared = job.points.size();
  switch (kind) {
    case HostileKind::kBadChunkLength: {
      std::string* positions = chunks[at].mutable_chunk()->mutable_positions();
      positions->resize(positions->size() - 1 - rng.Below(wire::kPositionStride - 1));
      break;
    }
    case HostileKind::kSecondHeader:
      chunks.insert(chunks.begin() + static_cast<ptrdiff_t>(at) + 1, HeaderOf(job, declared));
      break;
    case HostileKind::kWrongCount:
      if (rng.Below(2) == 0) {
        declared += 1 + rng.Below(100);
      } else {
        declared -= 1 + rng.Below(100);
      }
      break;
    case HostileKind::kNanCoordinate: {
      std::string* positions = chunks[at].mutable_chunk()->mutable_positions();
      const float nan = std::numeric_limits<float>::quiet_NaN();
      std::memcpy(positions->data() + sizeof(float) * rng.Below(positions->size() / sizeof(float)),
                  &nan, sizeof nan);
      break;
    }
    default:
      break;
  }
  std::vector<v1::JobRequest> stream;
  if (kind != HostileKind::kDataBeforeHeader) stream.push_back(HeaderOf(job, declared));
  stream.insert(stream.end(), chunks.begin(), chunks.end());
  if (kind == HostileKind::kDataBeforeHeader) {
    stream.insert(stream.begin() + 1 + static_cast<ptrdiff_t>(at), HeaderOf(job, declared));
  }
  stream.push_back(EndMarker());
  return stream;
}

// Writes `requests` until one fails (the call has ended); true when all went.
bool WriteAll(JobStream& stream, const std::vector<v1::JobRequest>& requests) {
  for (const v1::JobRequest& request : requests) {
    if (!stream.Write(request)) return false;
  }
  return true;
}

grpc::Status ReadToEnd(JobStream& stream) {
  v1::JobResponse response;
  while (stream.Read(&response)) {
  }
  return stream.Finish();
}

// The call as `kind` plays it, on `context` (prepared with any deadline).
grpc::Status Play(HostileKind kind, const GoodJob& job, v1::PointCloudService::Stub& stub, Rng& rng,
                  grpc::ClientContext& context) {
  std::unique_ptr<JobStream> stream =
      job.kind == GoodKind::kSimplify ? stub.Simplify(&context) : stub.Refine(&context);
  const std::vector<v1::JobRequest> chunks = ChunksOf(job.points);
  const std::vector<v1::JobRequest> some(chunks.begin(), chunks.begin() + rng.Below(chunks.size()));
  switch (kind) {
    case HostileKind::kCancelMidStream:
      if (stream->Write(HeaderOf(job, job.points.size()))) WriteAll(*stream, some);
      SleepFor(Between(rng, 0, 0.02));
      context.TryCancel();
      break;
    case HostileKind::kCancelMidJob:
      if (stream->Write(HeaderOf(job, job.points.size())) && WriteAll(*stream, chunks) &&
          stream->Write(EndMarker())) {
        stream->WritesDone();
      }
      SleepFor(Between(rng, 0, 0.15));
      context.TryCancel();
      break;
    case HostileKind::kShortDeadline:  // the deadline was set; the rest never comes
      if (stream->Write(HeaderOf(job, job.points.size()))) WriteAll(*stream, some);
      break;
    case HostileKind::kStall:
      stream->Write(HeaderOf(job, job.points.size()));
      break;
    default:
      if (WriteAll(*stream, MalformedStream(kind, job, rng))) stream->WritesDone();
  }
  return ReadToEnd(*stream);
}

}  // namespace

const char* HostileName(HostileKind kind) {
  switch (kind) {
    case HostileKind::kBadChunkLength:
      return "bad chunk length";
    case HostileKind::kSecondHeader:
      return "second header";
    case HostileKind::kWrongCount:
      return "wrong count";
    case HostileKind::kNanCoordinate:
      return "NaN coordinate";
    case HostileKind::kDataBeforeHeader:
      return "data before header";
    case HostileKind::kCancelMidStream:
      return "cancel mid-stream";
    case HostileKind::kCancelMidJob:
      return "cancel mid-job";
    case HostileKind::kShortDeadline:
      return "short deadline";
    case HostileKind::kStall:
      return "stalled client";
  }
  return "?";
}

HostileResult RunHostileCall(HostileKind kind, const GoodJob& job,
                             v1::PointCloudService::Stub& stub, Rng& rng,
                             double idle_timeout_seconds) {
  grpc::ClientContext context;
  if (kind == HostileKind::kShortDeadline) context.set_deadline(In(Between(rng, 0.05, 0.3)));
  if (kind == HostileKind::kStall) context.set_deadline(In(idle_timeout_seconds + 10));
  const auto start = Clock::now();
  HostileResult result;
  result.status = Play(kind, job, stub, rng, context);
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

bool IsExpected(HostileKind kind, const HostileResult& result, double idle_timeout_seconds) {
  const grpc::StatusCode code = result.status.error_code();
  switch (kind) {
    case HostileKind::kCancelMidStream:
      return code == grpc::StatusCode::CANCELLED;
    case HostileKind::kCancelMidJob:
      return code == grpc::StatusCode::CANCELLED || code == grpc::StatusCode::OK;
    case HostileKind::kShortDeadline:
      return code == grpc::StatusCode::DEADLINE_EXCEEDED;
    case HostileKind::kStall:
      return code == grpc::StatusCode::DEADLINE_EXCEEDED &&
             result.status.error_message().find("--idle-timeout") != std::string::npos &&
             result.seconds < idle_timeout_seconds + 5;
    default:
      return code == grpc::StatusCode::INVALID_ARGUMENT;
  }
}

bool IsRefusal(grpc::StatusCode code, const std::string& message) {
  return (code == grpc::StatusCode::RESOURCE_EXHAUSTED &&
          message.find("--max-jobs") != std::string::npos) ||
         (code == grpc::StatusCode::UNAVAILABLE &&
          message.find("shutting down") != std::string::npos);
}

}  // namespace pcm::soak
