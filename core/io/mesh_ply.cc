// The PLY mesh reader: `vertex` x y z and `face` vertex_indices (or vertex_index), in any
// element order and encoding; other elements and properties are skipped.
#include <algorithm>
#include <optional>
#include <vector>

#include "core/io/io_errors.h"
#include "core/io/mesh_readers.h"
#include "core/io/ply_header.h"
#include "core/io/ply_records.h"
#include "core/io/ply_vertex_reader.h"
#include "core/io/text_fields.h"

namespace pcm::io_internal {

namespace {

// Reads the records of a `face` element into polygons, fan-triangulating each.
class FaceReader {
 public:
  FaceReader(FileReader& file, const PlyHeader& header, const PlyElement& element,
             size_t index_property, uint64_t vertex_count)
      : file_(file),
        header_(header),
        element_(element),
        index_property_(index_property),
        vertex_count_(vertex_count) {}

  Status Read(std::vector<std::array<uint32_t, 3>>& faces);

 private:
  Status ReadAsciiRecord(uint64_t face);
  Status ReadBinaryRecord(uint64_t face);
  Status ReadBinaryIndices(uint64_t face, PlyScalar type, uint64_t count);
  // "" when index is a valid vertex index, else the problem.
  std::string IndexProblem(double index) const;
  std::string TooFewVertices(uint64_t count) const {
    return "has " + std::to_string(count) + " vertices (a face needs at least 3)";
  }
  Status Truncated(uint64_t face) const {
    return TruncatedAt(file_, "the file ends after " + std::to_string(face) + " of " +
                                  std::to_string(element_.count) + " declared faces");
  }

  FileReader& file_;
  const PlyHeader& header_;
  const PlyElement& element_;
  size_t index_property_;
  uint64_t vertex_count_;
  std::vector<uint32_t> polygon_;
};

Status FaceReader::Read(std::vector<std::array<uint32_t, 3>>& faces) {
  faces.reserve(file_.ReserveBound(element_.count, 8));
  bool ascii = header_.encoding == PlyEncoding::kAscii;
  for (uint64_t f = 0; f < element_.count; ++f) {
    polygon_.clear();
    PCM_RETURN_IF_ERROR(ascii ? ReadAsciiRecord(f) : ReadBinaryRecord(f));
    AppendFan(polygon_, faces);
  }
  return Status::Ok();
}

std::string FaceReader::IndexProblem(double index) const {
  if (index >= 0 && index < static_cast<double>(vertex_count_)) return "";
  return "vertex index " + std::to_string(static_cast<int64_t>(index)) +
         " out of range (allowed: 0 to " + std::to_string(vertex_count_ - 1) + ")";
}

Status FaceReader::ReadAsciiRecord(uint64_t face) {
  PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextContentLine(file_, false));
  auto error = [&](const std::string& message) {
    return LineError(file_.path(), file_.line_number(),
                     "face " + std::to_string(face) + ": " + message);
  };
  if (!line.has_value()) {
    return LineError(file_.path(), file_.line_number(),
                     "truncated: the file ends after " + std::to_string(face) + " of " +
                         std::to_string(element_.count) + " declared faces");
  }
  FieldScanner fields(*line, /*commas_separate=*/false);
  for (size_t p = 0; p < element_.properties.size(); ++p) {
    const PlyProperty& property = element_.properties[p];
    std::string_view field = fields.Next();
    if (field.empty()) return error("too few values: none for property " + Quote(property.name));
    if (!property.is_list()) continue;
    std::optional<int64_t> count = ParseInt(field);
    if (!count.has_value() || *count < 0) return error("invalid list count " + Quote(field));
    if (p == index_property_ && *count < 3) return error(TooFewVertices(*count));
    for (int64_t c = 0; c < *count; ++c) {
      std::string_view item = fields.Next();
      if (item.empty())
        return error("too few values: list " + Quote(property.name) + " ends early");
      if (p != index_property_) continue;
      std::optional<int64_t> index = ParseInt(item);
      if (!index.has_value()) return error("non-numeric vertex index " + Quote(item));
      std::string problem = IndexProblem(static_cast<double>(*index));
      if (!problem.empty()) return error(problem);
      polygon_.push_back(static_cast<uint32_t>(*index));
    }
  }
  if (std::string_view extra = fields.Next(); !extra.empty()) {
    return error("extra value " + Quote(extra) + " after the declared properties");
  }
  return Status::Ok();
}

Status FaceReader::ReadBinaryRecord(uint64_t face) {
  bool swap = header_.NeedsSwap();
  for (size_t p = 0; p < element_.properties.size(); ++p) {
    const PlyProperty& property = element_.properties[p];
    if (!property.is_list()) {
      PCM_ASSIGN_OR_RETURN(uint64_t skipped, file_.Skip(PlyScalarSize(property.type)));
      if (skipped < PlyScalarSize(property.type)) return Truncated(face);
      continue;
    }
    uint64_t count_offset = file_.offset();
    PCM_ASSIGN_OR_RETURN(std::optional<uint64_t> count,
                         ReadBinaryListCount(file_, *property.list_count, swap, property.name));
    if (!count.has_value()) return Truncated(face);
    if (p == index_property_) {
      if (*count < 3) {
        return ByteError(file_.path(), count_offset,
                         "face " + std::to_string(face) + ": " + TooFewVertices(*count));
      }
      PCM_RETURN_IF_ERROR(ReadBinaryIndices(face, property.type, *count));
    } else {
      PCM_ASSIGN_OR_RETURN(bool complete, SkipBinaryListItems(file_, property.type, *count));
      if (!complete) return Truncated(face);
    }
  }
  return Status::Ok();
}

Status FaceReader::ReadBinaryIndices(uint64_t face, PlyScalar type, uint64_t count) {
  size_t size = PlyScalarSize(type);
  bool swap = header_.NeedsSwap();
  for (uint64_t c = 0; c < count; ++c) {
    PCM_RETURN_IF_ERROR(file_.Fill(size));
    if (file_.available() < size) return Truncated(face);
    double index = LoadScalar(file_.data(), type, swap);
    std::string problem = IndexProblem(index);
    if (!problem.empty()) {
      return ByteError(file_.path(), file_.offset(),
                       "face " + std::to_string(face) + ": " + problem);
    }
    polygon_.push_back(static_cast<uint32_t>(index));
    file_.Consume(size);
  }
  return Status::Ok();
}

// The index list property of the face element: vertex_indices or vertex_index, integers.
Result<size_t> FindIndexProperty(const std::string& path, const PlyElement& faces) {
  std::optional<size_t> index = faces.Find("vertex_indices");
  if (!index.has_value()) index = faces.Find("vertex_index");
  if (!index.has_value()) {
    return LineError(path, faces.header_line,
                     "element 'face' has no 'vertex_indices' (or 'vertex_index') property");
  }
  const PlyProperty& property = faces.properties[*index];
  if (!property.is_list() || !PlyScalarIsInteger(property.type)) {
    return LineError(path, faces.header_line,
                     "property " + Quote(property.name) + " must be a list of integers");
  }
  return *index;
}

// Where the vertex and face elements are, checked to make a mesh.
struct MeshElements {
  size_t vertex = 0;
  size_t face = 0;
  size_t index_property = 0;  // in the face element
};

Result<MeshElements> FindMeshElements(const std::string& path, const PlyHeader& header) {
  std::optional<size_t> vertex_index = header.Find("vertex");
  std::optional<size_t> face_index = header.Find("face");
  if (!vertex_index.has_value() || !face_index.has_value()) {
    return LineError(path, header.end_line,
                     "no faces: a mesh needs a 'vertex' and a 'face' element in the header");
  }
  const PlyElement& vertex_element = header.elements[*vertex_index];
  const PlyElement& face_element = header.elements[*face_index];
  if (vertex_element.count == 0 || face_element.count == 0) {
    return LineError(path, face_element.header_line,
                     "no faces: the header declares " + std::to_string(vertex_element.count) +
                         " vertices and " + std::to_string(face_element.count) +
                         " faces (a mesh needs at least one of each)");
  }
  if (vertex_element.count > UINT32_MAX) {
    return LineError(path, vertex_element.header_line, "too many vertices for 32-bit indices");
  }
  PCM_ASSIGN_OR_RETURN(size_t index_property, FindIndexProperty(path, face_element));
  return MeshElements{*vertex_index, *face_index, index_property};
}

}  // namespace

Result<TriangleMesh> ReadPlyMesh(FileReader& file) {
  PCM_ASSIGN_OR_RETURN(PlyHeader header, ReadPlyHeader(file));
  PCM_ASSIGN_OR_RETURN(MeshElements where, FindMeshElements(file.path(), header));
  PCM_ASSIGN_OR_RETURN(PlyVertexReader vertices,
                       PlyVertexReader::Create(file.path(), header, where.vertex, false));
  PCM_RETURN_IF_ERROR(CheckPlyBodySize(file, header, header.elements.size()));
  TriangleMesh mesh;
  for (size_t e = 0; e < header.elements.size(); ++e) {
    if (e == where.vertex) {
      while (!vertices.done()) {
        PCM_ASSIGN_OR_RETURN(PointBatch chunk, vertices.ReadChunk(file, 64 * 1024));
        mesh.vertices.insert(mesh.vertices.end(), chunk.positions().begin(),
                             chunk.positions().end());
      }
    } else if (e == where.face) {
      FaceReader reader(file, header, header.elements[e], where.index_property, vertices.count());
      PCM_RETURN_IF_ERROR(reader.Read(mesh.faces));
    } else {
      PCM_RETURN_IF_ERROR(SkipPlyElement(file, header, header.elements[e]));
    }
  }
  PCM_RETURN_IF_ERROR(
      CheckNothingFollows(file, header, "the last element " + Quote(header.elements.back().name)));
  return mesh;
}

}  // namespace pcm::io_internal
