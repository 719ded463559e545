#include "client/remote_upload.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <span>
#include <vector>

#include <fmt/format.h>

#include "core/codec/pcmz_stream.h"
#include "core/io/first_chunk_ahead.h"
#include "server/pcmz_wire.h"

namespace pcm::client {
namespace {

Status FileError(const std::string& path, const std::string& what, int error_number) {
  return {StatusCodeForErrno(error_number),
          fmt::format("{}: cannot {}: {}", path, what, std::strerror(error_number))};
}

// Sends `bytes` of a .pcmz stream as pieces of at most wire::kPcmzPieceBytes.
bool SendPcmzBytes(std::span<const uint8_t> bytes, const WriteRequest& write) {
  v1::JobRequest request;
  for (size_t at = 0; at < bytes.size(); at += wire::kPcmzPieceBytes) {
    request.set_pcmz(bytes.data() + at, std::min(wire::kPcmzPieceBytes, bytes.size() - at));
    if (!write(request)) return false;
  }
  return true;
}

// The source's points as float chunks.
class ChunkUpload final : public Upload {
 public:
  ChunkUpload(PointSource& source, Attributes planes) : ahead_(source), planes_(planes) {}

  void DescribeIn(v1::JobHeader* header) const override {
    *header->mutable_cloud() = CloudHeaderOf(ahead_, planes_);
  }
  Result<bool> Send(const WriteRequest& write) override {
    v1::JobRequest request;
    return SendCloud(ahead_, [&](const PointBatch& chunk, size_t begin, size_t end) {
      wire::EncodeChunk(chunk, begin, end, planes_, request.mutable_chunk());
      return write(request);
    });
  }

 private:
  FirstChunkAhead ahead_;
  Attributes planes_;
};

// The source's points coded as .pcmz, each piece sent as the encoder emits it.
class CodedUpload final : public Upload {
 public:
  CodedUpload(PointSource& source, Attributes planes) : ahead_(source), planes_(planes) {}

  // REQUIRES: `precision` is positive and finite.
  Status Prepare(double precision) {
    const CloudInfo& info = ahead_.info();  // the origin is final: the first chunk is read
    PcmzCoding coding;
    coding.precision = precision;
    PCM_ASSIGN_OR_RETURN(options_, PcmzEncodeOptionsFor(PcmzWriteOptionsFor(
                                       coding, planes_, info.comments, info.origin)));
    return Status::Ok();
  }
  void DescribeIn(v1::JobHeader* header) const override {
    *header->mutable_cloud() = CloudHeaderOf(ahead_, planes_);
    header->set_pcmz_input(true);
  }
  Result<bool> Send(const WriteRequest& write) override {
    bool written = true;
    codec::PcmzEncoder encoder(options_, [&](std::vector<uint8_t> piece) {
      written = SendPcmzBytes(piece, write);
      return written ? Status::Ok() : CancelledError("the call ended");
    });
    while (true) {
      PCM_ASSIGN_OR_RETURN(PointBatch chunk, ahead_.Next());
      if (chunk.empty()) break;
      const Status added = encoder.Add(chunk);
      if (!written) return false;
      PCM_RETURN_IF_ERROR(added.WithContext("--upload-precision"));
    }
    const Status finished = encoder.Finish();
    if (!written) return false;
    PCM_RETURN_IF_ERROR(finished.WithContext("--upload-precision"));
    return true;
  }

 private:
  FirstChunkAhead ahead_;
  Attributes planes_;
  codec::PcmzEncodeOptions options_;
};

// A .pcmz file's bytes as they are; the stream's own header describes the cloud.
class FileUpload final : public Upload {
 public:
  FileUpload(std::string path, UniqueFile file) : path_(std::move(path)), file_(std::move(file)) {}

  void DescribeIn(v1::JobHeader* header) const override { header->set_pcmz_input(true); }
  Result<bool> Send(const WriteRequest& write) override {
    v1::JobRequest request;
    while (true) {
      PCM_ASSIGN_OR_RETURN(std::string piece, ReadPiece(file_.get(), path_, wire::kPcmzPieceBytes));
      if (piece.empty()) return true;
      request.set_pcmz(std::move(piece));
      if (!write(request)) return false;
    }
  }

 private:
  std::string path_;
  UniqueFile file_;
};

}  // namespace

Result<std::unique_ptr<Upload>> OpenUpload(const RemoteInput& input, bool with_planes) {
  if (!input.pcmz_file.empty()) {
    PCM_ASSIGN_OR_RETURN(UniqueFile file, OpenForReading(input.pcmz_file, "the input"));
    return std::unique_ptr<Upload>(std::make_unique<FileUpload>(input.pcmz_file, std::move(file)));
  }
  if (input.source == nullptr) return InvalidArgumentError("no source and no .pcmz file to send");
  const Attributes planes = with_planes ? input.source->info().attributes : Attributes{};
  if (!input.upload_precision) {
    return std::unique_ptr<Upload>(std::make_unique<ChunkUpload>(*input.source, planes));
  }
  const double precision = *input.upload_precision;
  if (!(precision > 0 && std::isfinite(precision))) {
    return InvalidArgumentError(
        fmt::format("--upload-precision {}: the grid step must be a positive number", precision));
  }
  auto coded = std::make_unique<CodedUpload>(*input.source, planes);
  PCM_RETURN_IF_ERROR(coded->Prepare(precision));
  return std::unique_ptr<Upload>(std::move(coded));
}

v1::CloudHeader CloudHeaderOf(const PointSource& source, const Attributes& attributes) {
  const CloudInfo& info = source.info();
  v1::CloudHeader cloud;
  *cloud.mutable_attributes() = wire::ToProto(attributes);
  if (info.point_count) cloud.set_point_count(*info.point_count);
  cloud.set_format(info.format);
  for (const std::string& c : info.comments) cloud.add_comments(c);
  *cloud.mutable_origin() = wire::ToProto(info.origin);
  return cloud;
}

Result<UniqueFile> OpenForReading(const std::string& path, const std::string& what) {
  UniqueFile file(std::fopen(path.c_str(), "rb"));
  if (!file) return FileError(path, "open " + what, errno);
  return file;
}

Result<std::string> ReadPiece(std::FILE* file, const std::string& path, size_t size) {
  std::string piece(size, '\0');
  piece.resize(std::fread(piece.data(), 1, piece.size(), file));
  if (std::ferror(file)) return FileError(path, "read", errno);
  return piece;
}

}  // namespace pcm::client
