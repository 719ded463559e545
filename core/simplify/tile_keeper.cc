#include "core/simplify/tile_keeper.h"

#include <array>
#include <cstring>
#include <string>
#include <type_traits>

namespace pcm::simplify_internal {
namespace {

constexpr char kSorted[] = "sorted";
constexpr char kResults[] = "results";
constexpr char kBudgets[] = "budgets";

// Arrays of plain values as bytes: each a 64-bit count, then its elements. Plain: fixed-size
// values without pointers (Eigen's fixed-size vectors are, though not trivially copyable by the
// standard's trait), which trivially destructible stands for here.
template <typename T>
constexpr bool kPlain = std::is_trivially_destructible_v<T> && !std::is_pointer_v<T>;

// A blob's arrays as pieces for TileScratch::Write, without copying them: they must outlive the
// write.
class BlobPieces {
 public:
  template <typename T>
  void Array(std::span<const T> values) {
    static_assert(kPlain<T>);
    counts_.at(arrays_) = values.size();
    pieces_.at(2 * arrays_) = AsBytes(&counts_[arrays_], sizeof(uint64_t));
    pieces_.at(2 * arrays_ + 1) = AsBytes(values.data(), values.size_bytes());
    ++arrays_;
  }
  std::span<const std::span<const uint8_t>> pieces() const {
    return std::span(pieces_).first(2 * arrays_);
  }

 private:
  static std::span<const uint8_t> AsBytes(const void* data, size_t size) {
    return {static_cast<const uint8_t*>(data), size};
  }
  static constexpr size_t kMaxArrays = 5;
  size_t arrays_ = 0;
  std::array<uint64_t, kMaxArrays> counts_{};
  std::array<std::span<const uint8_t>, 2 * kMaxArrays> pieces_{};
};

class BlobReader {
 public:
  BlobReader(std::span<const uint8_t> bytes, size_t tile, const char* name)
      : bytes_(bytes), tile_(tile), name_(name) {}
  template <typename T>
  Result<std::vector<T>> Array() {
    uint64_t n = 0;
    if (bytes_.size() - at_ < sizeof n) return Truncated();
    std::memcpy(&n, bytes_.data() + at_, sizeof n);
    at_ += sizeof n;
    if (n > (bytes_.size() - at_) / sizeof(T)) return Truncated();
    static_assert(kPlain<T>);
    std::vector<T> values(n);
    if (n > 0) std::memcpy(static_cast<void*>(values.data()), bytes_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return values;
  }

 private:
  Status Truncated() const {
    return DataLossError("tile " + std::to_string(tile_) + "'s " + name_ +
                         " blob is shorter than it was written");
  }
  std::span<const uint8_t> bytes_;
  size_t at_ = 0;
  size_t tile_;
  const char* name_;
};

}  // namespace

TileKeeper::TileKeeper(TileScratch* scratch, size_t tiles, const Cube& root)
    : scratch_(scratch),
      root_(root),
      leaf_counts_(tiles, 0),
      point_counts_(tiles, 0),
      sorted_(tiles),
      results_(tiles),
      budgets_(tiles) {}

TileKeeper::~TileKeeper() {
  if (scratch_ == nullptr) return;
  for (size_t t = 0; t < leaf_counts_.size(); ++t) Drop(t);
}

Status TileKeeper::PutSorted(size_t tile, SortedTile sorted) {
  leaf_counts_[tile] = sorted.leaves().size();
  point_counts_[tile] = sorted.points.size();
  if (scratch_ == nullptr) {
    sorted_[tile] = std::make_shared<const SortedTile>(std::move(sorted));
    return Status::Ok();
  }
  BlobPieces blob;
  blob.Array(sorted.leaves());
  blob.Array(std::span<const Vec3f>(sorted.points.positions()));
  return scratch_->Write(tile, kSorted, blob.pieces());
}

Result<std::shared_ptr<const SortedTile>> TileKeeper::Sorted(size_t tile) const {
  if (scratch_ == nullptr) return sorted_[tile];
  std::vector<Leaf> leaves(leaf_counts_[tile]);
  auto sorted = std::make_shared<SortedTile>();
  sorted->points.Resize(point_counts_[tile]);
  PCM_RETURN_IF_ERROR(ReadSorted(tile, leaves, sorted->points.positions()));
  sorted->tree = Octree::FromLeaves(root_, std::move(leaves));
  return std::shared_ptr<const SortedTile>(std::move(sorted));
}

Status TileKeeper::ReadSorted(size_t tile, std::span<Leaf> leaves,
                              std::span<Vec3f> positions) const {
  // Each array's count, then the array, read straight into place.
  uint64_t offset = 0;
  auto read_array = [&](std::span<uint8_t> into, uint64_t count) -> Status {
    uint64_t written = 0;
    PCM_RETURN_IF_ERROR(scratch_->ReadInto(tile, kSorted, offset,
                                           {reinterpret_cast<uint8_t*>(&written), sizeof written}));
    if (written != count) {
      return DataLossError("tile " + std::to_string(tile) + "'s sorted blob holds " +
                           std::to_string(written) + " elements where " + std::to_string(count) +
                           " were written");
    }
    PCM_RETURN_IF_ERROR(scratch_->ReadInto(tile, kSorted, offset + sizeof written, into));
    offset += sizeof written + into.size();
    return Status::Ok();
  };
  PCM_RETURN_IF_ERROR(
      read_array({reinterpret_cast<uint8_t*>(leaves.data()), leaves.size_bytes()}, leaves.size()));
  return read_array({reinterpret_cast<uint8_t*>(positions.data()), positions.size_bytes()},
                    positions.size());
}

Result<std::shared_ptr<const Octree>> TileKeeper::Leaves(size_t tile) const {
  if (scratch_ == nullptr) {
    const auto& sorted = sorted_[tile];
    return std::shared_ptr<const Octree>(sorted, &sorted->tree);
  }
  const uint64_t bytes = sizeof(uint64_t) + leaf_counts_[tile] * sizeof(Leaf);
  PCM_ASSIGN_OR_RETURN(const std::vector<uint8_t> blob_bytes,
                       scratch_->Read(tile, kSorted, 0, bytes));
  BlobReader blob(blob_bytes, tile, kSorted);
  PCM_ASSIGN_OR_RETURN(std::vector<Leaf> leaves, blob.Array<Leaf>());
  return std::make_shared<const Octree>(Octree::FromLeaves(root_, std::move(leaves)));
}

Result<std::vector<Vec3f>> TileKeeper::PointsOf(size_t tile, std::span<const Leaf> leaves) const {
  std::vector<Vec3f> points;
  if (scratch_ == nullptr) {
    const auto positions = sorted_[tile]->points.positions();
    for (const Leaf& leaf : leaves) {
      points.insert(points.end(), positions.begin() + leaf.begin,
                    positions.begin() + leaf.begin + leaf.count);
    }
    return points;
  }
  // Points start after the leaves' array and the points' count.
  const uint64_t first = 2 * sizeof(uint64_t) + leaf_counts_[tile] * sizeof(Leaf);
  for (size_t i = 0; i < leaves.size();) {
    size_t j = i + 1;  // leaves whose points follow one another: one read
    while (j < leaves.size() && leaves[j].begin == leaves[j - 1].begin + leaves[j - 1].count) ++j;
    const uint64_t begin = leaves[i].begin;
    const uint64_t count = leaves[j - 1].begin + leaves[j - 1].count - begin;
    PCM_ASSIGN_OR_RETURN(
        const std::vector<uint8_t> bytes,
        scratch_->Read(tile, kSorted, first + begin * sizeof(Vec3f), count * sizeof(Vec3f)));
    if (bytes.size() != count * sizeof(Vec3f)) {
      return DataLossError("tile " + std::to_string(tile) + "'s points are shorter than written");
    }
    const size_t at = points.size();
    points.resize(at + count);
    std::memcpy(static_cast<void*>(points.data() + at), bytes.data(), bytes.size());
    i = j;
  }
  return points;
}

Status TileKeeper::LoadPoints(size_t tile, Points& reuse) const {
  if (scratch_ == nullptr) {
    reuse.kept = sorted_[tile];
    return Status::Ok();
  }
  // Growing only: a smaller tile reuses the buffer without initialising it again.
  if (reuse.leaves.size() < leaf_counts_[tile]) reuse.leaves.resize(leaf_counts_[tile]);
  if (reuse.positions.size() < point_counts_[tile]) reuse.positions.resize(point_counts_[tile]);
  const std::span<Leaf> leaves(reuse.leaves.data(), leaf_counts_[tile]);
  const std::span<Vec3f> positions(reuse.positions.data(), point_counts_[tile]);
  PCM_RETURN_IF_ERROR(ReadSorted(tile, leaves, positions));
  reuse.leaf_count = leaves.size();
  reuse.point_count = positions.size();
  reuse.kept.reset();
  return Status::Ok();
}

Status TileKeeper::PutResults(size_t tile, LeafResults results) {
  if (scratch_ == nullptr) {
    results_[tile] = std::make_shared<const LeafResults>(std::move(results));
    return Status::Ok();
  }
  BlobPieces blob;
  blob.Array(std::span<const LeafSummary>(results.summaries));
  blob.Array(std::span<const Vec3f>(results.normals));
  blob.Array(std::span<const int8_t>(results.sign));
  blob.Array(std::span<const uint32_t>(results.part));
  blob.Array(std::span<const LeafGeometry>(results.geometries));
  return scratch_->Write(tile, kResults, blob.pieces());
}

Result<std::shared_ptr<const LeafResults>> TileKeeper::Results(size_t tile) const {
  if (scratch_ == nullptr) return results_[tile];
  PCM_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, scratch_->Read(tile, kResults, 0, ~0ull));
  BlobReader blob(bytes, tile, kResults);
  auto results = std::make_shared<LeafResults>();
  PCM_ASSIGN_OR_RETURN(results->summaries, blob.Array<LeafSummary>());
  PCM_ASSIGN_OR_RETURN(results->normals, blob.Array<Vec3f>());
  PCM_ASSIGN_OR_RETURN(results->sign, blob.Array<int8_t>());
  PCM_ASSIGN_OR_RETURN(results->part, blob.Array<uint32_t>());
  PCM_ASSIGN_OR_RETURN(results->geometries, blob.Array<LeafGeometry>());
  return std::shared_ptr<const LeafResults>(std::move(results));
}

Status TileKeeper::PutBudgets(size_t tile, std::vector<LeafBudget> budgets) {
  if (scratch_ == nullptr) {
    budgets_[tile] = std::move(budgets);
    return Status::Ok();
  }
  BlobPieces blob;
  blob.Array(std::span<const LeafBudget>(budgets));
  return scratch_->Write(tile, kBudgets, blob.pieces());
}

Result<std::vector<LeafBudget>> TileKeeper::Budgets(size_t tile) const {
  if (scratch_ == nullptr) return budgets_[tile];
  PCM_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, scratch_->Read(tile, kBudgets, 0, ~0ull));
  BlobReader blob(bytes, tile, kBudgets);
  return blob.Array<LeafBudget>();
}

void TileKeeper::Drop(size_t tile) {
  if (scratch_ == nullptr) {
    sorted_[tile].reset();
    results_[tile].reset();
    std::vector<LeafBudget>().swap(budgets_[tile]);
    return;
  }
  scratch_->Remove(tile, kSorted);
  scratch_->Remove(tile, kResults);
  scratch_->Remove(tile, kBudgets);
}

}  // namespace pcm::simplify_internal
