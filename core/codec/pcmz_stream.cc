#include "core/codec/pcmz_stream.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/codec/morton.h"
#include "core/geometry/kd_tree.h"

#include <tbb/parallel_for.h>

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
    if (pending_.size() == kBlocksAtOnce * size_t{options_.block_points}) {
      PCM_RETURN_IF_ERROR(Seal());
    }
  }
  return Status::Ok();
}

// Where the pending points split into blocks: every block_points points, and within those
// wherever a block would span 2^kMaxDepth cells or more an axis. Returns the run ends.
std::vector<size_t> PcmzEncoder::BlockEnds() const {
  const double step = header_.format.step;
  std::vector<size_t> ends;
  size_t start = 0;
  while (start < pending_.size()) {
    const size_t limit =
        std::min(pending_.size(), (start / options_.block_points + 1) * options_.block_points);
    int64_t lo[3], hi[3];
    size_t end = start;
    for (; end < limit; ++end) {
      int64_t cell[3];
      bool fits = true;
      for (int a = 0; a < 3; ++a) {
        cell[a] = GridCell(pending_.positions()[end][a], step);
        if (end > start)
          fits = fits && std::max(hi[a], cell[a]) - std::min(lo[a], cell[a]) < kBlockSpan;
      }
      if (!fits) break;
      for (int a = 0; a < 3; ++a) {
        lo[a] = end == start ? cell[a] : std::min(lo[a], cell[a]);
        hi[a] = end == start ? cell[a] : std::max(hi[a], cell[a]);
      }
    }
    ends.push_back(end);
    start = end;
  }
  return ends;
}

// Codes the pending points as blocks, several at once on the caller's threads, and sends them in
// order (after the header, the first time).
Status PcmzEncoder::Seal() {
  if (!header_sent_) {
    if (header_.format.step == 0) {
      const size_t first = std::min<size_t>(pending_.size(), options_.block_points);
      header_.format.step = first == 0 ? 1.0 : DerivedStep(pending_.positions().first(first));
    }
    PCM_RETURN_IF_ERROR(Send(HeaderBytes(header_)));
    header_sent_ = true;
  }
  const std::vector<size_t> ends = BlockEnds();
  std::vector<Result<std::vector<uint8_t>>> payloads(ends.size(), Status(InternalError("")));
  const Clock::time_point start = Clock::now();
  tbb::parallel_for(size_t{0}, ends.size(), [&](size_t b) {
    const size_t first = b == 0 ? 0 : ends[b - 1];
    PointBatch run(pending_.attributes());
    run.Reserve(ends[b] - first);
    for (size_t i = first; i < ends[b]; ++i) run.AppendFrom(pending_, i);
    payloads[b] = EncodeBlock(run, header_.format);
  });
  seconds_coding_ += SecondsSince(start);
  for (size_t b = 0; b < ends.size(); ++b) {
    const uint32_t count = static_cast<uint32_t>(ends[b] - (b == 0 ? 0 : ends[b - 1]));
    PCM_RETURN_IF_ERROR(EmitBlock(count, payloads[b]));
  }
  pending_.Clear();
  return Status::Ok();
}

Status PcmzEncoder::EmitBlock(uint32_t count, const Result<std::vector<uint8_t>>& payload) {
  if (!payload.ok()) {
    error_ = payload.status().WithContext("block " + std::to_string(blocks_));
    return *error_;
  }
  const uint64_t limit = uint64_t{count} * kMaxBlockBytesPerPoint + kBlockSlackBytes;
  if (payload->size() > limit) {
    error_ = InternalError("block " + std::to_string(blocks_) + ": coded in " +
                           std::to_string(payload->size()) + " bytes, over the format's " +
                           std::to_string(limit));
    return *error_;
  }
  PCM_RETURN_IF_ERROR(Send(BlockFrame(count, *payload)));
  ++blocks_;
  points_ += count;
  return Status::Ok();
}

Status PcmzEncoder::Finish() {
  if (error_) return *error_;
  PCM_RETURN_IF_ERROR(Seal());
  return Send(EndFrame(points_, blocks_));
}

}  // namespace pcm::codec
