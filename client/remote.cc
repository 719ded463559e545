#include "client/remote.h"

#include <cctype>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>
#include <thread>

#include <fmt/format.h>

#include "client/remote_output.h"
#include "client/remote_upload.h"
#include "core/io/first_chunk_ahead.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "pcm/v1/point_cloud.grpc.pb.h"
#include "server/pcmz_wire.h"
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

// The job's header: the cloud as `upload` describes it, the output asked for, the threads.
v1::JobRequest HeaderRequest(const Upload& upload, const RemoteOutput& output, int threads) {
  v1::JobRequest request;
  v1::JobHeader* header = request.mutable_header();
  upload.DescribeIn(header);
  if (!output.pcmz_file.empty()) *header->mutable_pcmz_output() = wire::ToProto(output.pcmz);
  header->set_threads(static_cast<uint32_t>(std::max(0, threads)));
  return request;
}

// The upload half, on its own thread: header, cloud, end marker, half-close. Stops at the first
// failed write (the call has ended; the reader sees why).
Status SendJob(grpc::ClientReaderWriter<v1::JobRequest, v1::JobResponse>& stream, Upload& upload,
               const v1::JobRequest& header, uint64_t* bytes_sent) {
  const WriteRequest write = [&](const v1::JobRequest& request) {
    *bytes_sent += request.ByteSizeLong();
    return stream.Write(request);
  };
  if (!write(header)) return Status::Ok();
  PCM_ASSIGN_OR_RETURN(const bool sent, upload.Send(write));
  if (!sent) return Status::Ok();
  v1::JobRequest end;
  end.mutable_end();
  if (write(end)) stream.WritesDone();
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

using JobStream = grpc::ClientReaderWriter<v1::JobRequest, v1::JobResponse>;

// Reads the answer until the server ends the call: progress to `on_progress`, output to
// `receiver`, the summary to `on_summary` (which returns its point count). On an output error,
// cancels the call and reads on until the cancellation lands; the error is returned.
Result<std::optional<uint64_t>> ReadAnswer(
    JobStream& stream, grpc::ClientContext& context, OutputReceiver& receiver,
    const std::function<void(const Progress&)>& on_progress,
    const std::function<uint64_t(const v1::JobResponse&)>& on_summary, Clock::time_point start,
    TransferStats* transfer) {
  Status output_status;
  std::optional<uint64_t> summary_points;
  v1::JobResponse response;
  while (stream.Read(&response)) {
    transfer->bytes_received += response.ByteSizeLong();
    if (!output_status.ok()) continue;
    switch (response.kind_case()) {
      case v1::JobResponse::kProgress:
        if (on_progress) on_progress(wire::FromProto(response.progress()));
        break;
      case v1::JobResponse::kSimplifySummary:
      case v1::JobResponse::kRefineSummary:
        summary_points = on_summary(response);
        break;
      case v1::JobResponse::kChunk:
      case v1::JobResponse::kPcmz:
        if (transfer->seconds_to_first_chunk == 0) {
          transfer->seconds_to_first_chunk = SecondsSince(start);
        }
        [[fallthrough]];
      default:  // the output header; or a message kind of a newer server, which it ignores
        output_status = receiver.Take(response);
    }
    if (!output_status.ok()) context.TryCancel();
  }
  PCM_RETURN_IF_ERROR(output_status);
  return summary_points;
}

// One job stream: uploads `header` and the cloud on a thread of its own, writes the output as
// `output` says, hands the summary message to `on_summary`, commits on OK.
Status RunRemoteJob(const RemoteOptions& remote, bool simplify, Upload& upload,
                    const v1::JobRequest& header, const RemoteOutput& output,
                    const std::function<void(const Progress&)>& on_progress,
                    const std::function<uint64_t(const v1::JobResponse&)>& on_summary,
                    TransferStats* transfer) {
  PCM_ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> channel, MakeChannel(remote));
  auto stub = v1::PointCloudService::NewStub(channel);
  const auto start = Clock::now();
  transfer->pcmz_upload = header.header().pcmz_input();
  transfer->pcmz_output = header.header().has_pcmz_output();
  grpc::ClientContext context;
  Prepare(remote, 0, &context);
  std::unique_ptr<JobStream> stream = simplify ? stub->Simplify(&context) : stub->Refine(&context);

  Status upload_status;
  std::thread uploader([&] {
    upload_status = SendJob(*stream, upload, header, &transfer->bytes_sent);
    if (!upload_status.ok()) context.TryCancel();
  });
  OutputReceiver receiver(output);
  Result<std::optional<uint64_t>> summary_points =
      ReadAnswer(*stream, context, receiver, on_progress, on_summary, start, transfer);
  uploader.join();
  const grpc::Status call_status = stream->Finish();
  transfer->seconds_total = SecondsSince(start);
  PCM_RETURN_IF_ERROR(upload_status);
  PCM_RETURN_IF_ERROR(summary_points.status());
  if (!call_status.ok()) return FromCall(call_status, remote.server);
  if (!*summary_points) {
    return InternalError(fmt::format("{}: the call ended OK without a summary", remote.server));
  }
  return receiver.Commit(**summary_points, remote.server);
}

}  // namespace

Result<RemoteSimplifyResult> RemoteSimplify(const RemoteOptions& remote, const RemoteInput& input,
                                            const SimplifyOptions& options,
                                            const RemoteOutput& output,
                                            const std::function<void(const Progress&)>& on_progress,
                                            int threads) {
  PCM_RETURN_IF_ERROR(ValidateSimplifyOptions(options));
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<Upload> upload, OpenUpload(input, /*with_planes=*/false));
  v1::JobRequest header = HeaderRequest(*upload, output, threads);
  *header.mutable_header()->mutable_simplify() = wire::ToProto(options);
  RemoteSimplifyResult result;
  PCM_RETURN_IF_ERROR(RunRemoteJob(
      remote, /*simplify=*/true, *upload, header, output, on_progress,
      [&](const v1::JobResponse& response) {
        result.summary = wire::FromProto(response.simplify_summary());
        return result.summary.stats.output_points;
      },
      &result.transfer));
  return result;
}

Result<RemoteRefineResult> RemoteRefine(const RemoteOptions& remote, const RemoteInput& input,
                                        const RefineOptions& options, const RemoteOutput& output,
                                        const std::function<void(const Progress&)>& on_progress,
                                        int threads) {
  PCM_RETURN_IF_ERROR(ValidateRefineOptions(options));
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<Upload> upload, OpenUpload(input, /*with_planes=*/true));
  v1::JobRequest header = HeaderRequest(*upload, output, threads);
  *header.mutable_header()->mutable_refine() = wire::ToProto(options);
  RemoteRefineResult result;
  PCM_RETURN_IF_ERROR(RunRemoteJob(
      remote, /*simplify=*/false, *upload, header, output, on_progress,
      [&](const v1::JobResponse& response) {
        result.summary = wire::FromProto(response.refine_summary());
        return result.summary.stats.output_points;
      },
      &result.transfer));
  return result;
}

namespace {

// Pieces of the mesh file sent as CompareRequest.mesh_chunk (the proto's limit).
constexpr size_t kMeshPieceBytes = size_t{1} << 20;

// The mesh_format for a mesh file starting with `start`, as ReadMesh tells formats apart: by the
// first bytes, then by the extension.
Result<std::string> MeshFormatOf(const std::string& path, std::string_view start) {
  if (start.starts_with("ply")) return std::string("ply");
  if (start.starts_with("OFF") || start.starts_with("NOFF")) return std::string("off");
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".ply" || extension == ".off") return extension.substr(1);
  return InvalidArgumentError(fmt::format(
      "{}: unknown mesh format: no 'ply' or 'OFF' magic and extension '{}' is not .ply or .off",
      path, extension));
}

// A mesh file being sent: opened, its first piece read and its format told, before the call.
struct MeshFile {
  std::string path;  // empty: no mesh
  UniqueFile file;
  std::string format;
  std::string next_piece;
};

Result<MeshFile> OpenMesh(const std::string& path) {
  MeshFile mesh{path, nullptr, "", ""};
  if (path.empty()) return mesh;
  PCM_ASSIGN_OR_RETURN(mesh.file, OpenForReading(path, "the mesh"));
  PCM_ASSIGN_OR_RETURN(mesh.next_piece, ReadPiece(mesh.file.get(), path, kMeshPieceBytes));
  PCM_ASSIGN_OR_RETURN(mesh.format, MeshFormatOf(path, mesh.next_piece));
  return mesh;
}

// The upload of a Compare call: header, mesh pieces, both clouds, end marker, half-close. Stops
// at the first failed write (the call has ended; Finish tells why).
Status UploadCompare(grpc::ClientWriter<v1::CompareRequest>& stream, PointSource& original,
                     PointSource& test, MeshFile& mesh, CompareMode mode, uint64_t* bytes_sent) {
  v1::CompareRequest request;
  v1::CompareHeader* header = request.mutable_header();
  header->set_mesh_format(mesh.format);
  *header->mutable_original() = CloudHeaderOf(original, original.info().attributes);
  *header->mutable_test() = CloudHeaderOf(test, test.info().attributes);
  header->set_mode(CompareModeName(mode));
  auto write = [&] {
    *bytes_sent += request.ByteSizeLong();
    return stream.Write(request);
  };
  if (!write()) return Status::Ok();
  while (!mesh.next_piece.empty()) {
    request.set_mesh_chunk(std::move(mesh.next_piece));
    if (!write()) return Status::Ok();
    PCM_ASSIGN_OR_RETURN(mesh.next_piece, ReadPiece(mesh.file.get(), mesh.path, kMeshPieceBytes));
  }
  for (PointSource* source : {&original, &test}) {
    const Attributes attributes = source->info().attributes;
    const bool is_original = source == &original;
    PCM_ASSIGN_OR_RETURN(
        const bool sent, SendCloud(*source, [&](const PointBatch& chunk, size_t begin, size_t end) {
          v1::PointChunk* out =
              is_original ? request.mutable_original_chunk() : request.mutable_test_chunk();
          wire::EncodeChunk(chunk, begin, end, attributes, out);
          return write();
        }));
    if (!sent) return Status::Ok();
  }
  request.mutable_end();
  if (write()) stream.WritesDone();
  return Status::Ok();
}

}  // namespace

Result<RemoteCompareResult> RemoteCompare(const RemoteOptions& remote, PointSource& original,
                                          PointSource& test, const std::string& mesh_path,
                                          CompareMode mode) {
  PCM_ASSIGN_OR_RETURN(MeshFile mesh, OpenMesh(mesh_path));
  PCM_ASSIGN_OR_RETURN(std::shared_ptr<grpc::Channel> channel, MakeChannel(remote));
  auto stub = v1::PointCloudService::NewStub(channel);
  const auto start = Clock::now();
  grpc::ClientContext context;
  Prepare(remote, 0, &context);
  v1::CompareResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::CompareRequest>> stream =
      stub->Compare(&context, &response);
  RemoteCompareResult result;
  FirstChunkAhead original_ahead(original), test_ahead(test);  // origins, for the header
  const Status upload =
      UploadCompare(*stream, original_ahead, test_ahead, mesh, mode, &result.transfer.bytes_sent);
  if (!upload.ok()) context.TryCancel();
  const grpc::Status call_status = stream->Finish();
  result.transfer.seconds_total = SecondsSince(start);
  PCM_RETURN_IF_ERROR(upload);
  if (!call_status.ok()) return FromCall(call_status, remote.server);
  result.transfer.bytes_received = response.ByteSizeLong();
  result.report_json = std::move(*response.mutable_report_json());
  result.report_text = std::move(*response.mutable_report_text());
  if (result.report_json.empty() || result.report_text.empty()) {
    return InternalError(fmt::format("{}: the call ended OK without a report", remote.server));
  }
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
