#include "core/codec/pcmz_stream.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/codec/morton.h"
#include "core/geometry/kd_tree.h"

namespace pcm::codec {

namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The power of two at or below `value` (> 0).
double PowerOfTwoBelow(double value) { return std::exp2(std::floor(std::log2(value))); }

constexpr int64_t kBlockSpan = int64_t{1} << kMaxDepth;  // cells a block may span an axis

}  // namespace

double DerivedStep(std::span<const Vec3f> positions) {
  float largest = 0;
  for (const Vec3f& p : positions) largest = std::max(largest, p.cwiseAbs().maxCoeff());
  // Below a float's step at the largest coordinate, a finer grid holds nothing more.
  const double finest = PowerOfTwoBelow(std::max(double(largest), 1e-30) * std::exp2(-23));
  const size_t sample = std::min<size_t>(positions.size(), 4096);
  std::vector<float> spacing;
  if (positions.size() > 1) {
    PointKdTree tree(positions);
    for (size_t k = 0; k < sample; ++k) {
      const size_t i = k * positions.size() / sample;
      const std::vector<Neighbour> near = tree.Nearest(positions[i], 2);
      if (near.size() == 2 && near[1].distance > 0) spacing.push_back(near[1].distance);
    }
  }
  if (spacing.empty()) return std::max(finest, 1.0 / 1024);
  std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
  return std::max(finest, spacing[spacing.size() / 2] * kStepPerSpacing);
}

Status ValidateEncodeOptions(const PcmzEncodeOptions& options) {
  if (options.step.has_value() && !(*options.step > 0 && std::isfinite(*options.step))) {
    return InvalidArgumentError("--precision " + std::to_string(*options.step) +
                                ": the grid step must be a positive number");
  }
  if (!(options.normal_tolerance_degrees >= 0.1 && options.normal_tolerance_degrees <= 45)) {
    return InvalidArgumentError("--normal-tolerance " +
                                std::to_string(options.normal_tolerance_degrees) +
                                ": must be in [0.1, 45] degrees");
  }
  if (options.block_points == 0 || options.block_points > kMaxBlockPoints) {
    return InvalidArgumentError("block size " + std::to_string(options.block_points) +
                                " is not in 1.." + std::to_string(kMaxBlockPoints));
  }
  if (!options.origin.allFinite()) return InvalidArgumentError("origin is not finite");
  return Status::Ok();
}

PcmzEncoder::PcmzEncoder(PcmzEncodeOptions options, Emit emit)
    : options_(std::move(options)), emit_(std::move(emit)), pending_(options_.planes) {
  header_.format.planes = options_.planes;
  header_.format.normals.tolerance_degrees = options_.normal_tolerance_degrees;
  header_.format.normals.bits = OctBitsFor(options_.normal_tolerance_degrees);
  header_.origin = options_.origin;
  header_.original_points = options_.original_points;
  header_.max_block_points = options_.block_points;
  header_.comments = options_.comments;
  header_.format.step = options_.step.value_or(0);
  pending_.Reserve(options_.block_points);
}

Status PcmzEncoder::Send(std::vector<uint8_t> bytes) {
  bytes_ += bytes.size();
  if (Status s = emit_(std::move(bytes)); !s.ok()) {
    error_ = s;
    return s;
  }
  return Status::Ok();
}

Status PcmzEncoder::Add(const PointBatch& chunk) {
  if (error_) return *error_;
  const Attributes& planes = options_.planes;
  if ((planes.normals && !chunk.has_normals()) || (planes.features && !chunk.has_features())) {
    return FailedPreconditionError("pcmz encoder: a chunk lacks the normals or tags it carries");
  }
  for (size_t i = 0; i < chunk.size(); ++i, ++added_) {
    if (!chunk.positions()[i].allFinite()) {
      return InvalidArgumentError("point " + std::to_string(added_) +
                                  ": its position is not finite");
    }
    pending_.AppendFrom(chunk, i);
    if (planes.normals) {
      Vec3f& n = pending_.normals()[pending_.size() - 1];
      const float length = n.norm();
      if (!(length > 0) || !std::isfinite(length)) {
        pending_.Resize(pending_.size() - 1);
        return InvalidArgumentError("point " + std::to_string(added_) +
                                    ": its normal is zero or not finite");
      }
      n /= length;
    }
    if (pending_.size() == options_.block_points) PCM_RETURN_IF_ERROR(Seal());
  }
  return Status::Ok();
}

// Codes the pending points as blocks of consecutive points, each spanning less than
// 2^kMaxDepth cells an axis, and sends them (after the header, the first time).
Status PcmzEncoder::Seal() {
  if (!header_sent_) {
    if (header_.format.step == 0) {
      header_.format.step = pending_.empty() ? 1.0 : DerivedStep(pending_.positions());
    }
    PCM_RETURN_IF_ERROR(Send(HeaderBytes(header_)));
    header_sent_ = true;
  }
  if (pending_.empty()) return Status::Ok();
  const double step = header_.format.step;
  size_t start = 0;
  while (start < pending_.size()) {
    int64_t lo[3], hi[3];
    size_t end = start;
    for (; end < pending_.size(); ++end) {
      bool fits = true;
      for (int a = 0; a < 3 && fits; ++a) {
        const int64_t cell = GridCell(pending_.positions()[end][a], step);
        const int64_t new_lo = end == start ? cell : std::min(lo[a], cell);
        const int64_t new_hi = end == start ? cell : std::max(hi[a], cell);
        fits = new_hi - new_lo < kBlockSpan;
      }
      if (!fits) break;
      for (int a = 0; a < 3; ++a) {
        const int64_t cell = GridCell(pending_.positions()[end][a], step);
        lo[a] = end == start ? cell : std::min(lo[a], cell);
        hi[a] = end == start ? cell : std::max(hi[a], cell);
      }
    }
    if (start == 0 && end == pending_.size()) {
      PCM_RETURN_IF_ERROR(EmitBlock(pending_));
    } else {
      PointBatch run(pending_.attributes());
      run.Reserve(end - start);
      for (size_t i = start; i < end; ++i) run.AppendFrom(pending_, i);
      PCM_RETURN_IF_ERROR(EmitBlock(run));
    }
    start = end;
  }
  pending_.Clear();
  return Status::Ok();
}

Status PcmzEncoder::EmitBlock(const PointBatch& block) {
  const Clock::time_point start = Clock::now();
  Result<std::vector<uint8_t>> payload = EncodeBlock(block, header_.format);
  seconds_coding_ += SecondsSince(start);
  if (!payload.ok()) {
    error_ = payload.status().WithContext("block " + std::to_string(blocks_));
    return *error_;
  }
  const uint64_t limit = uint64_t{block.size()} * kMaxBlockBytesPerPoint + kBlockSlackBytes;
  if (payload->size() > limit) {
    error_ = InternalError("block " + std::to_string(blocks_) + ": coded in " +
                           std::to_string(payload->size()) + " bytes, over the format's " +
                           std::to_string(limit));
    return *error_;
  }
  PCM_RETURN_IF_ERROR(Send(BlockFrame(static_cast<uint32_t>(block.size()), *payload)));
  ++blocks_;
  points_ += block.size();
  return Status::Ok();
}

Status PcmzEncoder::Finish() {
  if (error_) return *error_;
  PCM_RETURN_IF_ERROR(Seal());
  return Send(EndFrame(points_, blocks_));
}

}  // namespace pcm::codec
