// ReadMesh: format dispatch and the OFF mesh reader (the PLY one is in mesh_ply.cc).
#include "core/io/mesh_file.h"

#include <algorithm>
#include <memory>

#include "core/io/file_reader.h"
#include "core/io/format_detect.h"
#include "core/io/io_errors.h"
#include "core/io/mesh_readers.h"
#include "core/io/off_format.h"
#include "core/io/text_fields.h"

namespace pcm {

namespace io_internal {

void AppendFan(const std::vector<uint32_t>& polygon, std::vector<std::array<uint32_t, 3>>& faces) {
  for (size_t i = 1; i + 1 < polygon.size(); ++i) {
    faces.push_back({polygon[0], polygon[i], polygon[i + 1]});
  }
}

namespace {

// Parses one OFF face line "n i0 ... i(n-1) [color...]" into polygon.
Status ParseOffFace(FileReader& file, std::string_view line, uint64_t face, uint64_t vertex_count,
                    std::vector<uint32_t>& polygon) {
  auto error = [&](const std::string& message) {
    return LineError(file.path(), file.line_number(),
                     "face " + std::to_string(face) + ": " + message);
  };
  FieldScanner fields(line, /*commas_separate=*/false);
  std::string_view count_field = fields.Next();
  std::optional<int64_t> count = ParseInt(count_field);
  if (!count.has_value()) return error("non-numeric vertex count " + Quote(count_field));
  if (*count < 3) {
    return error("has " + std::to_string(*count) + " vertices (a face needs at least 3)");
  }
  polygon.clear();
  for (int64_t i = 0; i < *count; ++i) {
    std::string_view field = fields.Next();
    if (field.empty()) {
      return error("too few values: " + std::to_string(i) + " of " + std::to_string(*count) +
                   " vertex indices");
    }
    std::optional<int64_t> index = ParseInt(field);
    if (!index.has_value()) return error("non-numeric vertex index " + Quote(field));
    if (*index < 0 || static_cast<uint64_t>(*index) >= vertex_count) {
      return error("vertex index " + std::to_string(*index) + " out of range (allowed: 0 to " +
                   std::to_string(vertex_count - 1) + ")");
    }
    polygon.push_back(static_cast<uint32_t>(*index));
  }
  // Anything after the indices is a face color, which is allowed and ignored.
  return Status::Ok();
}

}  // namespace

Result<TriangleMesh> ReadOffMesh(FileReader& file) {
  PCM_ASSIGN_OR_RETURN(OffHeader header, ReadOffHeader(file));
  if (header.vertex_count == 0 || header.face_count == 0) {
    return LineError(file.path(), file.line_number(),
                     "no faces: the counts line declares " + std::to_string(header.vertex_count) +
                         " vertices and " + std::to_string(header.face_count) +
                         " faces (a mesh needs at least one of each)");
  }
  if (header.vertex_count > UINT32_MAX) {
    return LineError(file.path(), file.line_number(), "too many vertices for 32-bit indices");
  }
  PCM_RETURN_IF_ERROR(CheckOffBodySize(file, header, /*with_faces=*/true));
  TriangleMesh mesh;
  mesh.vertices.reserve(file.ReserveBound(header.vertex_count, 6));
  for (uint64_t i = 0; i < header.vertex_count; ++i) {
    PCM_ASSIGN_OR_RETURN(OffVertex vertex, ReadOffVertex(file, header, i));
    mesh.vertices.push_back(vertex.position);
  }
  mesh.faces.reserve(file.ReserveBound(header.face_count, 8));
  std::vector<uint32_t> polygon;
  for (uint64_t f = 0; f < header.face_count; ++f) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextOffLine(file));
    if (!line.has_value()) {
      return LineError(file.path(), file.line_number(),
                       "truncated: the file ends after " + std::to_string(f) + " of " +
                           std::to_string(header.face_count) + " declared faces");
    }
    PCM_RETURN_IF_ERROR(ParseOffFace(file, *line, f, header.vertex_count, polygon));
    AppendFan(polygon, mesh.faces);
  }
  PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextOffLine(file));
  if (line.has_value()) {
    return LineError(file.path(), file.line_number(),
                     "trailing data after the " + std::to_string(header.face_count) +
                         " declared faces: " + Quote(*line));
  }
  return mesh;
}

}  // namespace io_internal

Result<TriangleMesh> ReadMesh(const std::string& path) {
  using io_internal::FileReader;
  PCM_ASSIGN_OR_RETURN(std::unique_ptr<FileReader> file, FileReader::Open(path));
  PCM_RETURN_IF_ERROR(file->Fill(16));
  if (file->available() == 0) return io_internal::FileError(path, "empty file");
  std::string_view start(reinterpret_cast<const char*>(file->data()), file->available());
  std::string extension = io_internal::LowerExtension(path);
  if (io_internal::HasPlyMagic(start)) return io_internal::ReadPlyMesh(*file);
  if (io_internal::HasOffMagic(start)) return io_internal::ReadOffMesh(*file);
  if (extension == ".ply") return io_internal::ReadPlyMesh(*file);
  if (extension == ".off") return io_internal::ReadOffMesh(*file);
  return io_internal::FileError(path,
                                "unknown mesh format: no 'ply' or 'OFF' magic and extension " +
                                    io_internal::Quote(extension) + " is not .ply or .off");
}

}  // namespace pcm
