#include "core/io/pcmz_file.h"

#include <algorithm>
#include <charconv>
#include <cstring>

#include "core/io/file_reader.h"
#include "core/io/io_errors.h"
#include "core/io/output_file.h"
#include "core/io/readers.h"

namespace pcm {

namespace {

using io_internal::FileReader;
using io_internal::OutputFile;

class FileBytes final : public codec::ByteSource {
 public:
  explicit FileBytes(std::unique_ptr<FileReader> file) : file_(std::move(file)) {}
  Result<size_t> Read(std::span<uint8_t> out) override {
    size_t done = 0;
    while (done < out.size()) {
      PCM_RETURN_IF_ERROR(file_->Fill(std::min(out.size() - done, FileReader::kBufferSize)));
      const size_t n = std::min(out.size() - done, file_->available());
      if (n == 0) break;
      std::memcpy(out.data() + done, file_->data(), n);
      file_->Consume(n);
      done += n;
    }
    return done;
  }

 private:
  std::unique_ptr<FileReader> file_;
};

class PcmzSource final : public PcmzFileSource {
 public:
  PcmzSource(std::string path, std::unique_ptr<codec::PcmzReader> reader, bool read_normals,
             uint64_t file_bytes)
      : path_(std::move(path)), reader_(std::move(reader)), file_bytes_(file_bytes) {
    const codec::PcmzHeader& h = reader_->header();
    info_.format = "pcmz " + std::to_string(h.version);
    info_.attributes = h.format.planes;
    info_.attributes.normals = info_.attributes.normals && read_normals;
    if (h.total_points != 0) info_.point_count = h.total_points;
    info_.comments = h.comments;
    info_.origin = h.origin;
  }
  const CloudInfo& info() const override { return info_; }
  Result<PointBatch> Next() override {
    Result<PointBatch> block = reader_->Next();
    if (!block.ok()) return block.status().WithContext(path_);
    if (block->has_normals() == info_.attributes.normals) return block;
    PointBatch points(info_.attributes);
    points.Reserve(block->size());
    points.AppendAll(*block);
    return points;
  }
  const codec::PcmzHeader& header() const override { return reader_->header(); }
  uint64_t file_bytes() const override { return file_bytes_; }
  double seconds_decoding() const override { return reader_->seconds_decoding(); }

 private:
  std::string path_;
  std::unique_ptr<codec::PcmzReader> reader_;
  uint64_t file_bytes_;
  CloudInfo info_;
};

class PcmzWriter final : public PcmzFileWriter {
 public:
  PcmzWriter(std::unique_ptr<OutputFile> file, codec::PcmzEncodeOptions options)
      : file_(std::move(file)), encoder_(std::move(options), [this](std::vector<uint8_t> bytes) {
          return file_->Write(bytes.data(), bytes.size());
        }) {}

  Status Write(const PointBatch& chunk) override {
    if (file_->committed()) return FailedPreconditionError(file_->path() + ": Write after Commit");
    return encoder_.Add(chunk).WithContext(file_->path());
  }
  Status Commit() override {
    if (file_->committed()) return FailedPreconditionError(file_->path() + ": second Commit");
    PCM_RETURN_IF_ERROR(encoder_.Finish().WithContext(file_->path()));
    // The header's count, unknown while the blocks went out, is filled in: same size.
    codec::PcmzHeader header = encoder_.header();
    header.total_points = encoder_.points();
    const std::vector<uint8_t> bytes = codec::HeaderBytes(header);
    PCM_RETURN_IF_ERROR(file_->Write(bytes.data(), bytes.size(), off_t{0}));
    return file_->Commit();
  }
  PcmzWriteStats stats() const override {
    return {encoder_.points(), encoder_.blocks(), encoder_.bytes(), encoder_.header().format.step,
            encoder_.seconds_coding()};
  }

 private:
  std::unique_ptr<OutputFile> file_;
  codec::PcmzEncoder encoder_;
};

// The bytes as they came, each piece checked, the header's count filled in at the end.
class FrameWriter final : public PcmzFrameWriter {
 public:
  explicit FrameWriter(std::unique_ptr<OutputFile> file) : file_(std::move(file)) {}

  Status Write(std::span<const uint8_t> piece) override {
    if (error_) return *error_;
    if (ended_) return Fail("data after the end frame");
    std::span<const uint8_t> frame = piece;
    if (bytes_ == 0) {
      if (Status s = codec::CheckPreamble(piece); !s.ok()) return Fail(s.message());
      frame = piece.subspan(codec::kPreambleSize);
    }
    if (frame.size() < codec::kFrameHeadSize + codec::kFrameTailSize) {
      return Fail("a piece of " + std::to_string(piece.size()) + " bytes is not a whole frame");
    }
    Result<codec::FrameHead> head = codec::ParseFrameHead(frame, header_.max_block_points);
    if (!head.ok()) return Fail(head.status().message());
    if (frame.size() != codec::kFrameHeadSize + head->length + codec::kFrameTailSize) {
      return Fail("a frame of " + std::to_string(head->length) + " bytes came in a piece of " +
                  std::to_string(frame.size()));
    }
    if (Status crc = codec::CheckFrameCrc(frame); !crc.ok()) return Fail(crc.message());
    const auto body = frame.subspan(codec::kFrameHeadSize, head->length);
    const bool first = bytes_ == 0;
    if ((head->kind == codec::FrameKind::kHeader) != first) {
      return Fail(first ? "the stream does not start with its header" : "a second header");
    }
    if (first) {
      Result<codec::PcmzHeader> header = codec::ParseHeaderBody(body);
      if (!header.ok()) return Fail(header.status().message());
      header_ = std::move(*header);
    }
    if (head->kind == codec::FrameKind::kEnd) {
      Result<codec::EndTotals> totals = codec::ParseEndBody(body);
      if (!totals.ok()) return Fail(totals.status().message());
      header_.total_points = totals->total_points;
      ended_ = true;
    }
    if (Status s = file_->Write(piece.data(), piece.size()); !s.ok()) return Fail(s.message());
    bytes_ += piece.size();
    return Status::Ok();
  }

  Status Commit() override {
    if (error_) return *error_;
    if (!ended_) return Fail("the stream ended before its end frame");
    const std::vector<uint8_t> header = codec::HeaderBytes(header_);
    PCM_RETURN_IF_ERROR(file_->Write(header.data(), header.size(), off_t{0}));
    return file_->Commit();
  }
  uint64_t bytes() const override { return bytes_; }
  uint64_t points() const override { return ended_ ? header_.total_points : 0; }

 private:
  Status Fail(const std::string& message) {
    error_ =
        InvalidArgumentError(file_->path() + ": byte " + std::to_string(bytes_) + ": " + message);
    return *error_;
  }

  std::unique_ptr<OutputFile> file_;
  codec::PcmzHeader header_;
  uint64_t bytes_ = 0;
  bool ended_ = false;
  std::optional<Status> error_;
};

}  // namespace

Result<std::unique_ptr<PcmzFrameWriter>> PcmzFrameWriter::Open(const std::string& path) {
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<OutputFile> file, OutputFile::Create(path));
  return std::unique_ptr<PcmzFrameWriter>(std::make_unique<FrameWriter>(std::move(file)));
}

uint64_t OriginalPointsIn(const std::vector<std::string>& comments) {
  constexpr std::string_view kKey = "pcm original_points ";
  for (const std::string& comment : comments) {
    if (comment.compare(0, kKey.size(), kKey) != 0) continue;
    uint64_t value = 0;
    const char* first = comment.data() + kKey.size();
    const char* last = comment.data() + comment.size();
    auto [end, error] = std::from_chars(first, last, value);
    if (error == std::errc() && end == last) return value;
  }
  return 0;
}

PcmzWriteOptions PcmzWriteOptionsFor(const PcmzCoding& coding, Attributes attributes,
                                     std::vector<std::string> comments, const Vec3d& origin) {
  PcmzWriteOptions options;
  options.attributes = attributes;
  options.comments = std::move(comments);
  options.origin = origin;
  options.precision = coding.precision;
  options.normal_tolerance_degrees = coding.normal_tolerance_degrees;
  return options;
}

Result<codec::PcmzEncodeOptions> PcmzEncodeOptionsFor(const PcmzWriteOptions& options) {
  codec::PcmzEncodeOptions encode;
  encode.planes = options.attributes;
  encode.step = options.precision;
  encode.normal_tolerance_degrees = options.normal_tolerance_degrees;
  encode.block_points = options.block_points;
  encode.origin = options.origin;
  encode.comments = options.comments;
  encode.original_points = OriginalPointsIn(options.comments);
  PCM_RETURN_IF_ERROR(codec::ValidateEncodeOptions(encode));
  for (const std::string& comment : options.comments) {
    if (comment.find_first_of("\r\n") != std::string::npos) {
      return InvalidArgumentError("header comment " + io_internal::Quote(comment) +
                                  " contains a line break (one line per comment)");
    }
  }
  return encode;
}

Result<std::unique_ptr<PcmzFileWriter>> OpenPcmzWriter(const std::string& path,
                                                       const PcmzWriteOptions& options) {
  Result<codec::PcmzEncodeOptions> encode = PcmzEncodeOptionsFor(options);
  if (!encode.ok()) return encode.status().WithContext(path);
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<OutputFile> file, OutputFile::Create(path));
  return std::unique_ptr<PcmzFileWriter>(
      std::make_unique<PcmzWriter>(std::move(file), std::move(*encode)));
}

Result<std::unique_ptr<PcmzFileSource>> OpenPcmzFile(const std::string& path,
                                                     const ReadOptions& options) {
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<FileReader> file, FileReader::Open(path));
  return io_internal::OpenPcmzSource(std::move(file), options);
}

namespace io_internal {

Result<std::unique_ptr<PcmzFileSource>> OpenPcmzSource(std::unique_ptr<FileReader> file,
                                                       const ReadOptions& options) {
  const std::string path = file->path();
  const uint64_t size = file->size().value_or(0);
  Result<std::unique_ptr<codec::PcmzReader>> reader =
      codec::PcmzReader::Open(std::make_unique<FileBytes>(std::move(file)));
  if (!reader.ok()) return reader.status().WithContext(path);
  return std::unique_ptr<PcmzFileSource>(
      std::make_unique<PcmzSource>(path, std::move(*reader), options.read_normals, size));
}

}  // namespace io_internal

}  // namespace pcm
