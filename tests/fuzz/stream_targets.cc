#include "tests/fuzz/stream_targets.h"

#include <google/protobuf/stubs/logging.h>
#include <tbb/task_arena.h>

#include <memory>
#include <optional>

#include "core/compare/compare_summary.h"
#include "core/pipeline/engine.h"
#include "server/compare_upload.h"
#include "server/job_output.h"
#include "server/pcmz_upload.h"
#include "server/pcmz_wire.h"
#include "server/stream_source.h"
#include "server/wire.h"

namespace pcm::fuzz {
namespace {

// A call's request messages from bytes, as gRPC would hand them to the job (stream_targets.h).
template <typename Request>
class ByteMessages final : public server::MessageReader<Request> {
 public:
  explicit ByteMessages(Bytes bytes) : rest_(bytes) {
    // A string field that is not UTF-8 fails the parse, and protobuf would log each one.
    static const bool quiet = (google::protobuf::SetLogHandler(nullptr), true);
    (void)quiet;
  }

  Result<bool> Read(Request* request) override {
    uint32_t length = 0;
    if (rest_.size() < sizeof(length)) return false;
    for (size_t i = 0; i < sizeof(length); ++i) length |= uint32_t{rest_[i]} << (8 * i);
    rest_ = rest_.subspan(sizeof(length));
    if (length > rest_.size()) return false;
    if (length > static_cast<uint32_t>(wire::kMaxMessageBytes)) {
      return CancelledError("a message over the 4 MiB limit ended the call");
    }
    if (!request->ParseFromArray(rest_.data(), static_cast<int>(length))) {
      return CancelledError("a message that does not parse ended the call");
    }
    rest_ = rest_.subspan(length);
    return true;
  }

 private:
  Bytes rest_;
};

// The job's responses, checked against the message limit and dropped.
class DroppingWriter final : public server::ResponseWriter {
 public:
  bool SendOutput(v1::JobResponse message) override {
    Require(message.ByteSizeLong() <= static_cast<size_t>(wire::kMaxMessageBytes),
            "a response is within the message limit");
    return true;
  }
  Status Stopped() const override { return CancelledError("the call ended"); }
};

}  // namespace

// What the job reactor's RunSimplify and RunRefine do once the header is in.
Status RunJobStream(Bytes input, const ScratchDir& scratch) {
  if (input.empty()) return InvalidArgumentError("no input");
  const server::JobKind kind =
      (input[0] & 1) != 0 ? server::JobKind::kRefine : server::JobKind::kSimplify;
  ByteMessages<v1::JobRequest> reader(input.subspan(1));
  PCM_ASSIGN_OR_RETURN(const v1::JobHeader header, server::ReadJobHeader(reader, kind));
  PCM_ASSIGN_OR_RETURN(server::StreamSourceOptions source_options,
                       server::CloudSourceOptions(header.cloud(), kMaxStreamPoints));
  std::optional<PcmzCoding> pcmz_output;
  if (header.has_pcmz_output()) {
    PCM_ASSIGN_OR_RETURN(pcmz_output, wire::FromProto(header.pcmz_output()));
  }
  DroppingWriter writer;
  const SinkFactory sink = server::OpenResponseSink(writer, pcmz_output);
  EngineOptions engine;
  engine.max_output_points = kMaxStreamPoints;
  engine.work_dir = scratch.path();
  const JobContext context{.threads = 1};
  // Opens the upload and runs the job on it, as the reactor does for either kind.
  const auto run = [&](const auto& options, const auto& run_job) -> Status {
    PCM_ASSIGN_OR_RETURN(std::unique_ptr<server::UploadSource> source,
                         server::OpenUpload(reader, header, std::move(source_options)));
    const auto done = run_job(*source, sink, options, context, engine);
    if (!done.ok()) return done.status();
    (void)wire::ToProto(done.value());
    return Status::Ok();
  };
  if (kind == server::JobKind::kSimplify) {
    PCM_ASSIGN_OR_RETURN(const SimplifyOptions options, wire::FromProto(header.simplify()));
    return run(options, RunSimplifyJob);
  }
  PCM_ASSIGN_OR_RETURN(const RefineOptions options, wire::FromProto(header.refine()));
  source_options.info.attributes = {.normals = true, .features = true};
  return run(options, RunRefineJob);
}

// What the compare reactor's RunJob does.
Status RunCompareStream(Bytes input, const ScratchDir& scratch) {
  ByteMessages<v1::CompareRequest> reader(input);
  server::CompareUpload upload(reader, kMaxStreamPoints);
  PCM_RETURN_IF_ERROR(upload.ReadHeader());
  PCM_ASSIGN_OR_RETURN(const JobDirectory work_dir, JobDirectory::Create(scratch.path()));
  PCM_ASSIGN_OR_RETURN(const server::CompareInput compared, upload.ReadBody(work_dir.path()));
  const JobContext context{.threads = 1};
  tbb::task_arena arena(context.threads);
  const TriangleMesh* mesh = compared.mesh ? &*compared.mesh : nullptr;
  PCM_ASSIGN_OR_RETURN(const CompareReport report, arena.execute([&] {
    return Compare(compared.original, compared.test, mesh, upload.options(), context);
  }));
  (void)CompareJson(report).dump(2);
  (void)CompareText(report);
  return Status::Ok();
}

std::span<const Target> StreamTargets() {
  static constexpr Target kTargets[] = {
      {"job_stream", RunJobStream},
      {"compare_stream", RunCompareStream},
  };
  return kTargets;
}

}  // namespace pcm::fuzz
