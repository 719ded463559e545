// Binary little-endian PLY writer.
//
// The vertex count is known only at Commit, so the header is written first with count 0 and a
// last comment line ("comment pcm-padding..." ) whose length absorbs the count's digits: count
// digits + padding characters are always 20, the most a uint64 needs. At Commit the header is
// rewritten in place with the real count and a correspondingly shorter padding; its length
// never changes, and the file stays standard PLY. Readers drop the padding comment.
//
// Data goes through a 1 MiB buffer to "<path>.tmp-XXXXXX" (mkstemp) beside `path`, renamed onto
// `path` at Commit. The destructor removes the temporary file unless committed.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <vector>

#include "core/io/file_reader.h"
#include "core/io/io_errors.h"
#include "core/io/ply_header.h"
#include "core/io/point_file.h"

namespace pcm {

namespace {

using io_internal::ErrnoError;
using io_internal::UniqueFd;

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
  PlyWriter(std::string path, std::string temp_path, UniqueFd fd, PlyWriteOptions options)
      : path_(std::move(path)),
        temp_path_(std::move(temp_path)),
        fd_(std::move(fd)),
        options_(std::move(options)),
        doubles_(options_.origin != Vec3d::Zero()),
        record_size_((doubles_ ? 24 : 12) + (options_.attributes.normals ? 12 : 0) +
                     (options_.attributes.features ? 1 : 0)) {
    std::string header = Header(0);
    buffer_.resize(std::max(kBufferSize, header.size()));
    std::memcpy(buffer_.data(), header.data(), header.size());
    used_ = header.size();
  }

  ~PlyWriter() override {
    if (committed_) return;
    fd_.Reset();
    ::unlink(temp_path_.c_str());
  }

  Status Write(const PointBatch& chunk) override;
  Status Commit() override;

 private:
  std::string Header(uint64_t count) const;
  Status CheckChunk(const PointBatch& chunk) const;
  // Writes all of [data, data + size) at `offset`, or at the current position when nullopt.
  Status WriteFully(const uint8_t* data, size_t size, std::optional<off_t> offset);
  Status Flush();
  Status Fail(Status status) {
    error_ = status;
    return status;
  }

  std::string path_;
  std::string temp_path_;
  UniqueFd fd_;
  PlyWriteOptions options_;
  bool doubles_;  // positions as double x y z: origin + offset
  size_t record_size_;
  std::vector<uint8_t> buffer_;  // kBufferSize bytes (more only for a huge header)
  size_t used_ = 0;
  uint64_t count_ = 0;
  bool committed_ = false;
  std::optional<Status> error_;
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
  if (error_.has_value()) return *error_;
  if (committed_) return FailedPreconditionError(path_ + ": Write after Commit");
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

Status PlyWriter::WriteFully(const uint8_t* data, size_t size, std::optional<off_t> offset) {
  size_t done = 0;
  while (done < size) {
    ssize_t n = offset.has_value()
                    ? ::pwrite(fd_.get(), data + done, size - done, *offset + off_t(done))
                    : ::write(fd_.get(), data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Fail(ErrnoError(path_, "cannot write (temporary file " + temp_path_ + ")", errno));
    }
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

Status PlyWriter::Flush() {
  Status status = WriteFully(buffer_.data(), used_, std::nullopt);
  used_ = 0;
  return status;
}

Status PlyWriter::Commit() {
  if (error_.has_value()) return *error_;
  if (committed_) return FailedPreconditionError(path_ + ": second Commit");
  PCM_RETURN_IF_ERROR(Flush());
  std::string header = Header(count_);
  PCM_RETURN_IF_ERROR(
      WriteFully(reinterpret_cast<const uint8_t*>(header.data()), header.size(), off_t{0}));
  if (int error = fd_.Reset(); error != 0) {
    return Fail(ErrnoError(path_, "cannot close (temporary file " + temp_path_ + ")", error));
  }
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    return Fail(ErrnoError(path_, "cannot rename " + temp_path_ + " onto it", errno));
  }
  committed_ = true;
  return Status::Ok();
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
  std::string temp_path = path + ".tmp-XXXXXX";
  UniqueFd fd(::mkostemp(temp_path.data(), O_CLOEXEC));
  if (!fd.valid()) return ErrnoError(path, "cannot create temporary file " + temp_path, errno);
  // mkstemp creates the file 0600; a finished cloud is an ordinary file.
  (void)::fchmod(fd.get(), 0644);
  return std::unique_ptr<PointSink>(
      std::make_unique<PlyWriter>(path, std::move(temp_path), std::move(fd), options));
}

}  // namespace pcm
