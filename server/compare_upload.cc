#include "server/compare_upload.h"

#include <fmt/format.h>

namespace pcm::server {
namespace {

const char* MessageName(const v1::CompareRequest& request) {
  switch (request.kind_case()) {
    case v1::CompareRequest::kMeshChunk:
      return "a mesh_chunk";
    case v1::CompareRequest::kOriginalChunk:
      return "an original_chunk";
    case v1::CompareRequest::kTestChunk:
      return "a test_chunk";
    case v1::CompareRequest::kEnd:
      return "the end marker";
    default:
      return "an empty message";
  }
}

// Text from the client in a message: at most 40 characters.
std::string Clip(const std::string& text) {
  return text.size() <= 40 ? text : text.substr(0, 40) + "...";
}

// Appends a decoded chunk to `cloud`; errors get the cloud's name.
Status Append(Result<PointBatch> decoded, const char* name, PointBatch& cloud) {
  if (!decoded.ok()) return decoded.status().WithContext(name);
  cloud.AppendAll(*decoded);
  return Status::Ok();
}

PointBatch EmptyCloud(const StreamSourceOptions& options) {
  PointBatch cloud(options.info.attributes);
  if (options.info.point_count) cloud.Reserve(*options.info.point_count);
  return cloud;
}

}  // namespace

Status CompareUpload::ReadHeader() {
  v1::CompareRequest first;
  PCM_ASSIGN_OR_RETURN(const bool got, reader_.Read(&first));
  if (!got) return InvalidArgumentError("the stream closed before its header");
  ++messages_;
  if (!first.has_header()) {
    return InvalidArgumentError(
        fmt::format("data before the header: the first message is {}; it must be the header",
                    MessageName(first)));
  }
  const v1::CompareHeader& header = first.header();
  if (header.has_mode()) {
    const std::optional<CompareMode> mode = CompareModeNamed(header.mode());
    if (!mode) {
      return InvalidArgumentError(
          fmt::format("header: mode '{}' is not a report mode: expected auto, compact or refined",
                      Clip(header.mode())));
    }
    options_.mode = *mode;
  }
  if (!header.mesh_format().empty()) {
    PCM_RETURN_IF_ERROR(MeshUpload::CheckFormat(header.mesh_format()));
    mesh_format_ = header.mesh_format();
  }
  PCM_ASSIGN_OR_RETURN(original_options_,
                       CloudSourceOptions(header.original(), max_points_, "original.point_count"));
  PCM_ASSIGN_OR_RETURN(test_options_,
                       CloudSourceOptions(header.test(), max_points_, "test.point_count"));
  const auto& original_count = original_options_.declared_count;
  const auto& test_count = test_options_.declared_count;
  if (max_points_ > 0 && original_count && test_count &&
      *original_count + *test_count > max_points_) {
    return ResourceExhaustedError(fmt::format(
        "header: original.point_count {} and test.point_count {} make {} points, over this "
        "server's limit of {} points a job (--max-points-per-job)",
        *original_count, *test_count, *original_count + *test_count, max_points_));
  }
  // Compare uses every plane a cloud has: the original's normals (D2), the test's tags.
  original_options_.info.attributes = original_options_.declared;
  test_options_.info.attributes = test_options_.declared;
  original_.emplace(original_options_);
  return Status::Ok();
}

Result<CompareInput> CompareUpload::ReadBody(const std::filesystem::path& work_dir) {
  if (!mesh_format_.empty()) {
    PCM_ASSIGN_OR_RETURN(mesh_, MeshUpload::Create(work_dir, mesh_format_));
  }
  CompareInput input{EmptyCloud(original_options_), EmptyCloud(test_options_), std::nullopt};
  v1::CompareRequest request;
  while (true) {
    PCM_ASSIGN_OR_RETURN(const bool got, reader_.Read(&request));
    if (!got) {
      return InvalidArgumentError(fmt::format(
          "the input stream closed after {} messages (original {} points, test {}) without an "
          "end marker",
          messages_, original_points(), test_points()));
    }
    ++messages_;
    switch (request.kind_case()) {
      case v1::CompareRequest::kHeader:
        return InvalidArgumentError(
            fmt::format("a second header as message {}: send the header once, first", messages_));
      case v1::CompareRequest::kMeshChunk:
        PCM_RETURN_IF_ERROR(AddMeshPiece(request.mesh_chunk()));
        break;
      case v1::CompareRequest::kOriginalChunk:
        PCM_RETURN_IF_ERROR(AddOriginal(request.original_chunk(), input));
        break;
      case v1::CompareRequest::kTestChunk:
        PCM_RETURN_IF_ERROR(AddTest(request.test_chunk(), input));
        break;
      case v1::CompareRequest::kEnd:
        PCM_RETURN_IF_ERROR(End(input));
        return input;
      case v1::CompareRequest::KIND_NOT_SET:
        return InvalidArgumentError(fmt::format(
            "message {} of the stream is empty (no header, mesh piece, chunk or end marker)",
            messages_));
    }
  }
}

Status CompareUpload::AddMeshPiece(const std::string& piece) {
  if (mesh_format_.empty()) {
    return InvalidArgumentError(
        "a mesh_chunk, but the header's mesh_format is empty: name the mesh's format (off or "
        "ply) in the header");
  }
  if (part_ != Part::kMesh) {
    return InvalidArgumentError(fmt::format(
        "a mesh_chunk after the point chunks began (message {}): send the mesh's pieces before "
        "the first point chunk",
        messages_));
  }
  return mesh_->Append(piece);
}

Status CompareUpload::AddOriginal(const v1::PointChunk& chunk, CompareInput& input) {
  if (part_ == Part::kTest) {
    return InvalidArgumentError(
        fmt::format("an original_chunk after {} test chunks: send every original chunk before "
                    "the first test chunk",
                    test_->chunks()));
  }
  PCM_RETURN_IF_ERROR(EndMesh(input));
  return Append(original_->Decode(chunk), "original", input.original);
}

Status CompareUpload::AddTest(const v1::PointChunk& chunk, CompareInput& input) {
  PCM_RETURN_IF_ERROR(StartTest(input, "the first test chunk came"));
  return Append(test_->Decode(chunk), "test", input.test);
}

Status CompareUpload::EndMesh(CompareInput& input) {
  if (part_ != Part::kMesh) return Status::Ok();
  part_ = Part::kOriginal;
  if (!mesh_) return Status::Ok();
  PCM_ASSIGN_OR_RETURN(input.mesh, mesh_->Read());
  mesh_.reset();
  return Status::Ok();
}

Status CompareUpload::StartTest(CompareInput& input, const char* ended) {
  if (part_ == Part::kTest) return Status::Ok();
  PCM_RETURN_IF_ERROR(EndMesh(input));
  PCM_RETURN_IF_ERROR(original_->CheckEnd(ended).WithContext("original"));
  if (original_->points() == 0) {
    return InvalidArgumentError(
        fmt::format("original: no points before {}: send the original's chunks first", ended));
  }
  test_.emplace(test_options_, original_->points());
  part_ = Part::kTest;
  return Status::Ok();
}

Status CompareUpload::End(CompareInput& input) {
  PCM_RETURN_IF_ERROR(StartTest(input, "the end marker came"));
  PCM_RETURN_IF_ERROR(test_->CheckEnd("the end marker came").WithContext("test"));
  if (test_->points() == 0) {
    return InvalidArgumentError("test: no points before the end marker came");
  }
  IntoOriginalFrame(original_options_.info.origin, input.test, test_options_.info.origin,
                    input.mesh ? &*input.mesh : nullptr);
  return Status::Ok();
}

}  // namespace pcm::server
