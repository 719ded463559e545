#include "client/remote.h"

#include <chrono>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "grpc/health/v1/health.grpc.pb.h"
#include "pcm/v1/point_cloud.grpc.pb.h"
#include "server/service_config.h"
#include "server/wire.h"

namespace pcm::client {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void Prepare(const RemoteOptions& remote, double default_timeout, grpc::ClientContext* context) {
  if (!remote.auth_token.empty()) {
    context->AddMetadata("authorization", "Bearer " + remote.auth_token);
  }
  const double timeout = remote.timeout_seconds > 0 ? remote.timeout_seconds : default_timeout;
  if (timeout > 0) {
    context->set_deadline(std::chrono::system_clock::now() +
                          std::chrono::duration_cast<std::chrono::system_clock::duration>(
                              std::chrono::duration<double>(timeout)));
  }
}

Status FromCall(const grpc::Status& status, const std::string& server) {
  if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED) {
    return {StatusCode::kUnknown,
            fmt::format("{}: UNAUTHENTICATED: {}", server, status.error_message())};
  }
  return wire::FromGrpcStatus(status).WithContext(server);
}

v1::JobRequest HeaderRequest(const PointSource& source, const Attributes& attributes, int threads) {
  v1::JobRequest request;
  v1::JobHeader* header = request.mutable_header();
  const CloudInfo& info = source.info();
  v1::CloudHeader* cloud = header->mutable_cloud();
  *cloud->mutable_attributes() = wire::ToProto(attributes);
  if (info.point_count) cloud->set_point_count(*info.point_count);
  cloud->set_format(info.format);
  for (const std::string& c : info.comments) cloud->add_comments(c);
  header->set_threads(static_cast<uint32_t>(std::max(0, threads)));
  return request;
}

// The upload half, on its own thread: header, chunks, end marker, half-close. Stops at the
// first failed write (the call has ended; the reader sees why).
Status Upload(grpc::ClientReaderWriter<v1::JobRequest, v1::JobResponse>& stream,
              PointSource& source, const v1::JobRequest& header, uint64_t* bytes_sent) {
  const Attributes attributes = wire::FromProto(header.header().cloud().attributes());
  *bytes_sent += header.ByteSizeLong();
  if (!stream.Write(header)) return Status::Ok();
  v1::JobRequest request;
  while (true) {
    PCM_ASSIGN_OR_RETURN(PointBatch chunk, source.Next());
    if (chunk.empty()) break;
    for (size_t begin = 0; begin < chunk.size(); begin += wire::kChunkPoints) {
      const size_t end = std::min(chunk.size(), begin + wire::kChunkPoints);
      wire::EncodeChunk(chunk, begin, end, attributes, request.mutable_chunk());
      *bytes_sent += request.ByteSizeLong();
      if (!stream.Write(request)) return Status::Ok();
    }
  }
  request.mutable_end();
  *bytes_sent += request.ByteSizeLong();
  if (stream.Write(request)) stream.WritesDone();
  return Status::Ok();
}

}  // namespace

Result<std::shared_ptr<grpc::Channel>> MakeChannel(const RemoteOptions& options) {
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (!options.tls_ca_file.empty()) {
    PCM_ASSIGN_OR_RETURN(std::string ca, server::ReadSmallFile(options.tls_ca_file));
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = std::move(ca);
    credentials = grpc::SslCredentials(ssl);
  }
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(wire::kMaxMessageBytes);
  arguments.SetMaxSendMessageSize(wire::kMaxMessageBytes);
  arguments.SetInt(GRPC_ARG_HTTP2_STREAM_LOOKAHEAD_BYTES, wire::kStreamWindowBytes);
  arguments.SetInt(GRPC_ARG_HTTP2_MAX_FRAME_SIZE, wire::kMaxFrameBytes);
  arguments.SetLoadBalancingPolicyName("round_robin");
  return grpc::CreateCustomChannel(options.server, credentials, arguments);
}

namespace {

// One job stream: uploads `header` and the source's chunks on a thread of its own, writes the
// output through the sink, hands the summary message to `on_summary`, commits on OK.
Status RunRemoteJob(const RemoteOptions& remote, bool simplify, PointSource& source,
                    const v1::JobRequest& header, const SinkFactory& open_sink,
                    const std::function<void(const Progress&)>& on_progress,
                    const std::function<uint64_t(const v1::JobResponse&)>& on_summary,
                    TransferStats* transfer) {
  PCM_ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> channel, MakeChannel(remote));
  auto stub = v1::PointCloudService::NewStub(channel);
  const auto start = Clock::now();
  grpc::ClientContext context;
  Prepare(remote, 0, &context);
  std::unique_ptr<grpc::ClientReaderWriter<v1::JobRequest, v1::JobResponse>> stream =
      simplify ? stub->Simplify(&context) : stub->Refine(&context);

  Status upload_status;
  std::thread uploader([&] {
    upload_status = Upload(*stream, source, header, &transfer->bytes_sent);
    if (!upload_status.ok()) context.TryCancel();
  });

  std::unique_ptr<PointSink> sink;
  Status sink_status;
  std::optional<uint64_t> summary_points;
  uint64_t chunks = 0, points = 0;
  const Attributes output{.normals = true, .features = true};
  v1::JobResponse response;
  while (stream->Read(&response)) {
    transfer->bytes_received += response.ByteSizeLong();
    if (!sink_status.ok()) continue;  // drain until the cancellation lands
    switch (response.kind_case()) {
      case v1::JobResponse::kProgress:
        if (on_progress) on_progress(wire::FromProto(response.progress()));
        break;
      case v1::JobResponse::kOutputHeader: {
        const v1::OutputHeader& out = response.output_header();
        Result<std::unique_ptr<PointSink>> opened =
            open_sink(std::vector<std::string>(out.comments().begin(), out.comments().end()));
        if (opened.ok()) {
          sink = std::move(opened).value();
        } else {
          sink_status = opened.status();
        }
        break;
      }
      case v1::JobResponse::kChunk: {
        if (chunks == 0) transfer->seconds_to_first_chunk = SecondsSince(start);
        if (!sink) {
          sink_status = InternalError("the server sent output before its output header");
          break;
        }
        Result<PointBatch> batch =
            wire::DecodeChunk(response.chunk(), output, output, {chunks, points});
        sink_status = batch.ok() ? sink->Write(*batch) : batch.status().WithContext("output");
        ++chunks;
        if (batch.ok()) points += batch->size();
        break;
      }
      case v1::JobResponse::kSimplifySummary:
      case v1::JobResponse::kRefineSummary:
        summary_points = on_summary(response);
        break;
      default:
        break;  // a message kind of a newer server: ignore
    }
    if (!sink_status.ok()) context.TryCancel();
  }
  uploader.join();
  const grpc::Status call_status = stream->Finish();
  transfer->seconds_total = SecondsSince(start);
  PCM_RETURN_IF_ERROR(upload_status);
  PCM_RETURN_IF_ERROR(sink_status);
  if (!call_status.ok()) return FromCall(call_status, remote.server);
  if (!summary_points || !sink) {
    return InternalError(
        fmt::format("{}: the call ended OK without output or summary", remote.server));
  }
  if (points != *summary_points) {
    return DataLossError(fmt::format("{}: received {} points, the summary says {}", remote.server,
                                     points, *summary_points));
  }
  return sink->Commit();
}

}  // namespace

Result<RemoteSimplifyResult> RemoteSimplify(const RemoteOptions& remote, PointSource& source,
                                            const SimplifyOptions& options,
                                            const SinkFactory& open_sink,
                                            const std::function<void(const Progress&)>& on_progress,
                                            int threads) {
  PCM_RETURN_IF_ERROR(ValidateSimplifyOptions(options));
  v1::JobRequest header = HeaderRequest(source, Attributes{}, threads);  // positions only
  *header.mutable_header()->mutable_simplify() = wire::ToProto(options);
  RemoteSimplifyResult result;
  PCM_RETURN_IF_ERROR(RunRemoteJob(
      remote, /*simplify=*/true, source, header, open_sink, on_progress,
      [&](const v1::JobResponse& response) {
        result.summary = wire::FromProto(response.simplify_summary());
        return result.summary.stats.output_points;
      },
      &result.transfer));
  return result;
}

Result<RemoteRefineResult> RemoteRefine(const RemoteOptions& remote, PointSource& source,
                                        const RefineOptions& options, const SinkFactory& open_sink,
                                        const std::function<void(const Progress&)>& on_progress,
                                        int threads) {
  PCM_RETURN_IF_ERROR(ValidateRefineOptions(options));
  v1::JobRequest header = HeaderRequest(source, source.info().attributes, threads);
  *header.mutable_header()->mutable_refine() = wire::ToProto(options);
  RemoteRefineResult result;
  PCM_RETURN_IF_ERROR(RunRemoteJob(
      remote, /*simplify=*/false, source, header, open_sink, on_progress,
      [&](const v1::JobResponse& response) {
        result.summary = wire::FromProto(response.refine_summary());
        return result.summary.stats.output_points;
      },
      &result.transfer));
  return result;
}

Result<std::string> CheckHealth(const RemoteOptions& remote, const std::string& service) {
  PCM_ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> channel, MakeChannel(remote));
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  Prepare(remote, 5, &context);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(service);
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) return FromCall(status, remote.server);
  return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
}

}  // namespace pcm::client
