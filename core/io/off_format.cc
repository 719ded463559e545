#include "core/io/off_format.h"

#include <array>
#include <cmath>

#include "core/io/io_errors.h"
#include "core/io/ply_vertex_reader.h"
#include "core/io/text_fields.h"

namespace pcm::io_internal {

Result<std::optional<std::string_view>> NextOffLine(FileReader& file) {
  for (;;) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextContentLine(file, true));
    if (!line.has_value()) return line;
    std::string_view content = line->substr(0, line->find('#'));
    if (!IsBlank(content)) return std::optional<std::string_view>(content);
  }
}

namespace {

Status ParseOffCounts(FileReader& file, FieldScanner& fields, OffHeader& header) {
  std::array<std::string_view, 3> text = {fields.Next(), fields.Next(), fields.Next()};
  std::array<std::optional<int64_t>, 3> counts = {ParseInt(text[0]), ParseInt(text[1]),
                                                  ParseInt(text[2])};
  for (int i = 0; i < 3; ++i) {
    // The edge count is often missing or wrong in real files; it is never used.
    if (i == 2 && text[2].empty()) break;
    if (!counts[i].has_value() || *counts[i] < 0) {
      return LineError(file.path(), file.line_number(),
                       "malformed counts line: expected 'vertices faces edges' (integers >= 0), "
                       "saw " +
                           Quote(text[i]));
    }
  }
  if (!fields.Next().empty()) {
    return LineError(file.path(), file.line_number(),
                     "malformed counts line: more than 3 values (expected 'vertices faces edges')");
  }
  header.vertex_count = static_cast<uint64_t>(*counts[0]);
  header.face_count = static_cast<uint64_t>(*counts[1]);
  return Status::Ok();
}

}  // namespace

Result<OffHeader> ReadOffHeader(FileReader& file) {
  PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextOffLine(file));
  if (!line.has_value()) return FileError(file.path(), "empty file");
  OffHeader header;
  FieldScanner fields(*line, /*commas_separate=*/false);
  std::string_view magic = fields.Next();
  if (magic == "NOFF") {
    header.normals = true;
  } else if (magic != "OFF") {
    return LineError(file.path(), file.line_number(),
                     "bad magic: expected 'OFF' or 'NOFF', saw " + Quote(magic));
  }
  FieldScanner rest = fields;
  if (rest.Next().empty()) {
    PCM_ASSIGN_OR_RETURN(line, NextOffLine(file));
    if (!line.has_value()) {
      return LineError(file.path(), file.line_number(),
                       "truncated header: the file ends before the counts line");
    }
    fields = FieldScanner(*line, /*commas_separate=*/false);
  }
  PCM_RETURN_IF_ERROR(ParseOffCounts(file, fields, header));
  return header;
}

Status CheckOffBodySize(const FileReader& file, const OffHeader& header, bool with_faces) {
  if (!file.size().has_value()) return Status::Ok();
  constexpr uint64_t kMinLine = 2;
  const uint64_t body = file.RemainingBound();
  const uint64_t lines = body / kMinLine + 1;  // the last line needs no "\n"
  const uint64_t faces = with_faces ? header.face_count : 0;
  if (header.vertex_count <= lines && faces <= lines - header.vertex_count) return Status::Ok();
  const std::string what = header.vertex_count > lines
                               ? std::to_string(header.vertex_count) + " vertices"
                               : std::to_string(header.vertex_count) + " vertices and " +
                                     std::to_string(header.face_count) + " faces";
  return LineError(file.path(), file.line_number(),
                   "truncated: the counts line declares " + what +
                       ", lines of at least 2 bytes each, more than the " + std::to_string(body) +
                       " bytes after it hold (the file ends at byte " +
                       std::to_string(*file.size()) + ")");
}

Result<OffVertex> ReadOffVertex(FileReader& file, const OffHeader& header, uint64_t index) {
  PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextOffLine(file));
  auto error = [&](const std::string& message) {
    return LineError(file.path(), file.line_number(), message);
  };
  if (!line.has_value()) {
    return error("truncated: the file ends after " + std::to_string(index) + " of " +
                 std::to_string(header.vertex_count) + " declared points");
  }
  std::array<float, 6> values{};
  size_t expected = header.normals ? 6 : 3;
  FloatFields fields = ParseFloatFields(*line, false, std::span(values).first(expected));
  if (!fields.bad.empty()) {
    return error("non-numeric value " + Quote(fields.bad) + " in column " +
                 std::to_string(fields.bad_column) + " of vertex line (point index " +
                 std::to_string(index) + ")");
  }
  if (fields.count != expected) {
    return error("vertex line has " + std::to_string(fields.count) + " values, expected " +
                 std::to_string(expected) + (header.normals ? " (x y z nx ny nz)" : " (x y z)") +
                 " for point index " + std::to_string(index) + " of " +
                 std::to_string(header.vertex_count));
  }
  OffVertex vertex;
  vertex.position = Vec3f(values[0], values[1], values[2]);
  for (int axis = 0; axis < 3; ++axis) {
    if (!std::isfinite(values[axis])) return error(CoordinateProblem(index, axis, values[axis]));
  }
  if (header.normals) vertex.normal = Vec3f(values[3], values[4], values[5]);
  return vertex;
}

}  // namespace pcm::io_internal
