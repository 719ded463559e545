// Writes the seed corpora of the stream targets (stream_targets.h) from small clouds and a mesh
// made by make_seeds.sh: Simplify and Refine calls with chunks or .pcmz pieces, and Compare calls
// with and without a mesh. Usage: pcm_fuzz_stream_seeds CORPUS_DIR DENSE.ply COMPACT.ply
// COMPACT.pcmz MESH.off
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/io/point_file.h"
#include "pcm/v1/point_cloud.pb.h"
#include "server/wire.h"

namespace pcm {
namespace {

namespace fs = std::filesystem;

// The stream targets' framing: each message as a 4-byte little-endian length and its bytes.
class Stream {
 public:
  explicit Stream(std::string prefix = "") : bytes_(std::move(prefix)) {}
  template <typename Message>
  void Add(const Message& message) {
    const std::string body = message.SerializeAsString();
    const uint32_t length = static_cast<uint32_t>(body.size());
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<char>((length >> (8 * i)) & 0xff));
    bytes_ += body;
  }
  bool WriteTo(const fs::path& path) const {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes_;
    return static_cast<bool>(out);
  }

 private:
  std::string bytes_;
};

std::string Contents(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void Describe(const PointBatch& points, const std::vector<std::string>& comments,
              v1::CloudHeader* cloud) {
  *cloud->mutable_attributes() = wire::ToProto(points.attributes());
  cloud->set_point_count(points.size());
  cloud->set_format("ply binary_little_endian");
  for (const std::string& comment : comments) cloud->add_comments(comment);
}

// The points in chunks of `per_chunk`, as `chunk` messages of `Request`.
template <typename Request, typename Mutable>
void AddChunks(const PointBatch& points, size_t per_chunk, Stream& stream, Mutable chunk_of) {
  for (size_t begin = 0; begin < points.size(); begin += per_chunk) {
    Request request;
    wire::EncodeChunk(points, begin, std::min(points.size(), begin + per_chunk),
                      points.attributes(), chunk_of(request));
    stream.Add(request);
  }
}

v1::JobRequest End() {
  v1::JobRequest end;
  end.mutable_end();
  return end;
}

int Run(const fs::path& corpus, const fs::path& dense_path, const fs::path& compact_path,
        const fs::path& pcmz_path, const fs::path& mesh_path) {
  Result<PointBatch> dense = ReadPointFile(dense_path.string(), ReadOptions{.read_normals = false});
  Result<std::unique_ptr<PointSource>> compact_source = OpenPointFile(compact_path.string());
  if (!dense.ok() || !compact_source.ok()) {
    std::fprintf(stderr, "cannot read the clouds\n");
    return 1;
  }
  const std::vector<std::string> comments = (*compact_source)->info().comments;
  Result<PointBatch> compact = ReadRest(**compact_source);
  if (!compact.ok()) return 1;
  const auto chunk = [](v1::JobRequest& r) { return r.mutable_chunk(); };
  fs::create_directories(corpus / "job_stream");
  fs::create_directories(corpus / "compare_stream");
  bool written = true;

  for (const bool pcmz_output : {false, true}) {
    Stream simplify(std::string(1, '\0'));
    v1::JobRequest header;
    Describe(*dense, {}, header.mutable_header()->mutable_cloud());
    header.mutable_header()->mutable_simplify()->set_rate(0.2);
    if (pcmz_output) header.mutable_header()->mutable_pcmz_output()->set_format_version(1);
    simplify.Add(header);
    AddChunks<v1::JobRequest>(*dense, 128, simplify, chunk);
    simplify.Add(End());
    written &= simplify.WriteTo(corpus / "job_stream" /
                                (pcmz_output ? "simplify-pcmz-output" : "simplify-chunks"));
  }
  {
    Stream refine(std::string(1, '\1'));
    v1::JobRequest header;
    Describe(*compact, comments, header.mutable_header()->mutable_cloud());
    header.mutable_header()->mutable_refine()->set_factor(2);
    refine.Add(header);
    AddChunks<v1::JobRequest>(*compact, 32, refine, chunk);
    refine.Add(End());
    written &= refine.WriteTo(corpus / "job_stream" / "refine-chunks");
  }
  {
    Stream refine(std::string(1, '\1'));
    v1::JobRequest header;
    header.mutable_header()->set_pcmz_input(true);
    header.mutable_header()->mutable_refine()->set_rate(1);
    refine.Add(header);
    const std::string pcmz = Contents(pcmz_path);
    const size_t third = pcmz.size() / 3 + 1;
    for (size_t begin = 0; begin < pcmz.size(); begin += third) {
      v1::JobRequest piece;
      piece.set_pcmz(pcmz.substr(begin, third));
      refine.Add(piece);
    }
    refine.Add(End());
    written &= refine.WriteTo(corpus / "job_stream" / "refine-pcmz-input");
  }

  for (const bool with_mesh : {false, true}) {
    Stream compare;
    v1::CompareRequest header;
    Describe(*dense, {}, header.mutable_header()->mutable_original());
    Describe(*compact, comments, header.mutable_header()->mutable_test());
    if (with_mesh) header.mutable_header()->set_mesh_format("off");
    compare.Add(header);
    if (with_mesh) {
      v1::CompareRequest piece;
      piece.set_mesh_chunk(Contents(mesh_path));
      compare.Add(piece);
    }
    AddChunks<v1::CompareRequest>(*dense, 128, compare,
                                  [](v1::CompareRequest& r) { return r.mutable_original_chunk(); });
    AddChunks<v1::CompareRequest>(*compact, 32, compare,
                                  [](v1::CompareRequest& r) { return r.mutable_test_chunk(); });
    v1::CompareRequest end;
    end.mutable_end();
    compare.Add(end);
    written &= compare.WriteTo(corpus / "compare_stream" / (with_mesh ? "with-mesh" : "compact"));
  }
  if (!written) std::fprintf(stderr, "cannot write the seeds under %s\n", corpus.c_str());
  return written ? 0 : 1;
}

}  // namespace
}  // namespace pcm

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR DENSE.ply COMPACT.ply COMPACT.pcmz MESH.off\n",
                 argv[0]);
    return 2;
  }
  return pcm::Run(argv[1], argv[2], argv[3], argv[4], argv[5]);
}
