// Binary little-endian PLY writer.
//
// The vertex count is known only at Commit, so the header is written first with count 0 and a
// last comment line ("comment pcm-padding..." ) whose length absorbs the count's digits: count
// digits + padding characters are always 20, the most a uint64 needs. At Commit the header is
// rewritten in place with the real count and a correspondingly shorter padding; its length
// never changes, and the file stays standard PLY. Readers drop the padding comment.
//
// Data goes through a 1 MiB buffer to an OutputFile, which appears under `path` at Commit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "core/io/io_errors.h"
#include "core/io/output_file.h"
#include "core/io/ply_header.h"
#include "core/io/point_file.h"

namespace pcm {

namespace {

using io_internal::OutputFile;

constexpr size_t kBufferSize = size_t{1} << 20;
constexpr size_t kCountWidth = 20;  // digits of the largest uint64

// Appends a float as 4 little-endian bytes.
inline uint8_t* PutFloat(uint8_t* out, float value) {
  uint32_t bits = std::bit_cast<uint32_t>(value);
  if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap32(bits);
  std::memcpy(out, &bits, sizeof(bits));
  return out + sizeof(bits);
}

// Appends a double as 8 little-endian bytes.
inline uint8_t* PutDouble(uint8_t* out, double value) {
  uint64_t bits = std::bit_cast<uint64_t>(value);
  if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap64(bits);
  std::memcpy(out, &bits, sizeof(bits));
  return out + sizeof(bits);
}

class PlyWriter final : public PointSink {
 public:
  PlyWriter(std::unique_ptr<OutputFile> file, PlyWriteOptions options)
      : path_(file->path()),
        file_(std::move(file)),
        options_(std::move(options)),
        doubles_(options_.origin != Vec3d::Zero()),
        record_size_((doubles_ ? 24 : 12) + (options_.attributes.normals ? 12 : 0) +
                     (options_.attributes.features ? 1 : 0)) {
    std::string header = Header(0);
    buffer_.resize(std::max(kBufferSize, header.size()));
    std::memcpy(buffer_.data(), header.data(), header.size());
    used_ = header.size();
  }

  Status Write(const PointBatch& chunk) override;
  Status Commit() override;

 private:
  std::string Header(uint64_t count) const;
  Status CheckChunk(const PointBatch& chunk) const;
  Status Flush();

  std::string path_;
  std::unique_ptr<OutputFile> file_;
  PlyWriteOptions options_;
  bool doubles_;  // positions as double x y z: origin + offset
  size_t record_size_;
  std::vector<uint8_t> buffer_;  // kBufferSize bytes (more only for a huge header)
  size_t used_ = 0;
  uint64_t count_ = 0;
};

std::string PlyWriter::Header(uint64_t count) const {
  std::string count_text = std::to_string(count);
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  for (const std::string& comment : options_.comments) header += "comment " + comment + "\n";
  header += "element vertex " + count_text + "\n";
  header += doubles_ ? "property double x\nproperty double y\nproperty double z\n"
                     : "property float x\nproperty float y\nproperty float z\n";
  if (options_.attributes.normals) {
    header += "property float nx\nproperty float ny\nproperty float nz\n";
  }
  if (options_.attributes.features) header += "property uchar feature\n";
  header += "comment " + std::string(io_internal::kPlyPaddingComment) +
            std::string(kCountWidth - count_text.size(), '.') + "\n";
  return header + "end_header\n";
}

Status PlyWriter::CheckChunk(const PointBatch& chunk) const {
  if ((options_.attributes.normals && !chunk.has_normals()) ||
      (options_.attributes.features && !chunk.has_features())) {
    return FailedPreconditionError(path_ +
                                   ": chunk lacks the normals or features the writer "
                                   "was opened with");
  }
  std::span<const Vec3f> positions = chunk.positions();
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) {
      return InvalidArgumentError(path_ + ": point index " + std::to_string(count_ + i) +
                                  ": non-finite coordinate (coordinates must be finite)");
    }
  }
  return Status::Ok();
}

Status PlyWriter::Write(const PointBatch& chunk) {
  if (file_->error().has_value()) return *file_->error();
  if (file_->committed()) return FailedPreconditionError(path_ + ": Write after Commit");
  PCM_RETURN_IF_ERROR(CheckChunk(chunk));
  std::span<const Vec3f> positions = chunk.positions();
  std::span<const Vec3f> normals = chunk.normals();
  std::span<const Feature> features = chunk.features();
  for (size_t i = 0; i < positions.size(); ++i) {
    if (used_ + record_size_ > buffer_.size()) PCM_RETURN_IF_ERROR(Flush());
    uint8_t* out = buffer_.data() + used_;
    if (doubles_) {
      for (int axis = 0; axis < 3; ++axis) {
        out = PutDouble(out, options_.origin[axis] + double{positions[i][axis]});
      }
    } else {
      for (int axis = 0; axis < 3; ++axis) out = PutFloat(out, positions[i][axis]);
    }
    if (options_.attributes.normals) {
      for (int axis = 0; axis < 3; ++axis) out = PutFloat(out, normals[i][axis]);
    }
    if (options_.attributes.features) *out = static_cast<uint8_t>(features[i]);
    used_ += record_size_;
  }
  count_ += positions.size();
  return Status::Ok();
}

Status PlyWriter::Flush() {
  Status status = file_->Write(buffer_.data(), used_);
  used_ = 0;
  return status;
}

Status PlyWriter::Commit() {
  if (file_->error().has_value()) return *file_->error();
  if (file_->committed()) return FailedPreconditionError(path_ + ": second Commit");
  PCM_RETURN_IF_ERROR(Flush());
  std::string header = Header(count_);
  PCM_RETURN_IF_ERROR(
      file_->Write(reinterpret_cast<const uint8_t*>(header.data()), header.size(), off_t{0}));
  return file_->Commit();
}

}  // namespace

Result<std::unique_ptr<PointSink>> OpenPlyWriter(const std::string& path,
                                                 const PlyWriteOptions& options) {
  for (const std::string& comment : options.comments) {
    if (comment.find_first_of("\r\n") != std::string::npos) {
      return InvalidArgumentError(path + ": header comment " + io_internal::Quote(comment) +
                                  " contains a line break (one line per comment)");
    }
  }
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<OutputFile> file, OutputFile::Create(path));
  return std::unique_ptr<PointSink>(std::make_unique<PlyWriter>(std::move(file), options));
}

}  // namespace pcm
