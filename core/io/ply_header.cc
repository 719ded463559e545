#include "core/io/ply_header.h"

#include <bit>
#include <string>
#include <unordered_set>
#include <utility>

#include "core/io/io_errors.h"
#include "core/io/text_fields.h"

namespace pcm::io_internal {

size_t PlyScalarSize(PlyScalar type) {
  switch (type) {
    case PlyScalar::kInt8:
    case PlyScalar::kUint8:
      return 1;
    case PlyScalar::kInt16:
    case PlyScalar::kUint16:
      return 2;
    case PlyScalar::kInt32:
    case PlyScalar::kUint32:
    case PlyScalar::kFloat32:
      return 4;
    case PlyScalar::kFloat64:
      return 8;
  }
  return 0;
}

bool PlyScalarIsInteger(PlyScalar type) {
  return type != PlyScalar::kFloat32 && type != PlyScalar::kFloat64;
}

std::optional<PlyScalar> PlyScalarFromName(std::string_view name) {
  struct Entry {
    std::string_view name;
    PlyScalar type;
  };
  static constexpr Entry kNames[] = {
      {"char", PlyScalar::kInt8},      {"int8", PlyScalar::kInt8},
      {"uchar", PlyScalar::kUint8},    {"uint8", PlyScalar::kUint8},
      {"short", PlyScalar::kInt16},    {"int16", PlyScalar::kInt16},
      {"ushort", PlyScalar::kUint16},  {"uint16", PlyScalar::kUint16},
      {"int", PlyScalar::kInt32},      {"int32", PlyScalar::kInt32},
      {"uint", PlyScalar::kUint32},    {"uint32", PlyScalar::kUint32},
      {"float", PlyScalar::kFloat32},  {"float32", PlyScalar::kFloat32},
      {"double", PlyScalar::kFloat64}, {"float64", PlyScalar::kFloat64},
  };
  for (const Entry& entry : kNames) {
    if (entry.name == name) return entry.type;
  }
  return std::nullopt;
}

const char* PlyEncodingName(PlyEncoding encoding) {
  switch (encoding) {
    case PlyEncoding::kAscii:
      return "ascii";
    case PlyEncoding::kBinaryLittleEndian:
      return "binary_little_endian";
    case PlyEncoding::kBinaryBigEndian:
      return "binary_big_endian";
  }
  return "unknown";
}

std::optional<size_t> PlyElement::Find(std::string_view property_name) const {
  for (size_t i = 0; i < properties.size(); ++i) {
    if (properties[i].name == property_name) return i;
  }
  return std::nullopt;
}

std::optional<size_t> PlyElement::FixedRecordSize() const {
  size_t size = 0;
  for (const PlyProperty& property : properties) {
    if (property.is_list()) return std::nullopt;
    size += PlyScalarSize(property.type);
  }
  return size;
}

std::optional<size_t> PlyHeader::Find(std::string_view element_name) const {
  for (size_t i = 0; i < elements.size(); ++i) {
    if (elements[i].name == element_name) return i;
  }
  return std::nullopt;
}

bool PlyHeader::NeedsSwap() const {
  if (encoding == PlyEncoding::kAscii) return false;
  bool file_little = encoding == PlyEncoding::kBinaryLittleEndian;
  return file_little != (std::endian::native == std::endian::little);
}

namespace {

constexpr const char* kAllowedTypes =
    "char uchar short ushort int uint float double int8 uint8 int16 uint16 int32 uint32 "
    "float32 float64";

// Parses header lines one at a time; keeps what it has seen so far.
class HeaderParser {
 public:
  explicit HeaderParser(FileReader& file) : file_(file) {}

  Result<PlyHeader> Run();

 private:
  Status Error(const std::string& message) const {
    return LineError(file_.path(), file_.line_number(), message);
  }
  Status ParseMagic();
  Status ParseFormat(FieldScanner& fields);
  Status ParseElement(FieldScanner& fields);
  Status ParseProperty(FieldScanner& fields);
  Result<PlyScalar> ParseType(std::string_view name) const;

  FileReader& file_;
  PlyHeader header_;
  bool has_format_ = false;
  // Names seen so far, so that duplicates are found in constant time: the elements', and the
  // properties' of the last element.
  std::unordered_set<std::string> element_names_;
  std::unordered_set<std::string> property_names_;
};

Status HeaderParser::ParseMagic() {
  // Checked on raw bytes, so a binary file without newlines is "bad magic", not "line too long".
  PCM_RETURN_IF_ERROR(file_.Fill(16));
  if (file_.available() == 0) return FileError(file_.path(), "empty file");
  std::string_view start(reinterpret_cast<const char*>(file_.data()), file_.available());
  if (!start.starts_with("ply\n") && !start.starts_with("ply\r\n")) {
    return LineError(file_.path(), 1,
                     "bad magic: expected 'ply' on the first line, saw " +
                         Quote(start.substr(0, start.find('\n'))));
  }
  return file_.ReadLine().status();
}

Result<PlyHeader> HeaderParser::Run() {
  PCM_RETURN_IF_ERROR(ParseMagic());
  for (;;) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, file_.ReadLine());
    if (!line.has_value()) {
      return LineError(file_.path(), file_.line_number(),
                       "truncated header: the file ends before 'end_header'");
    }
    if (file_.offset() > kMaxPlyHeaderBytes) {
      return Error("header longer than " + std::to_string(kMaxPlyHeaderBytes) +
                   " bytes (1 MiB, the most pcm reads) and no 'end_header' yet");
    }
    FieldScanner fields(*line, /*commas_separate=*/false);
    std::string_view keyword = fields.Next();
    if (keyword == "comment") {
      std::string_view text = line->substr(line->find("comment") + 7);
      if (!text.empty() && (text[0] == ' ' || text[0] == '\t')) text.remove_prefix(1);
      if (!text.starts_with(kPlyPaddingComment)) header_.comments.emplace_back(text);
    } else if (keyword == "obj_info" || keyword.empty()) {
      // Ignored.
    } else if (keyword == "format") {
      PCM_RETURN_IF_ERROR(ParseFormat(fields));
    } else if (keyword == "element") {
      PCM_RETURN_IF_ERROR(ParseElement(fields));
    } else if (keyword == "property") {
      PCM_RETURN_IF_ERROR(ParseProperty(fields));
    } else if (keyword == "end_header") {
      if (!has_format_) return Error("header has no 'format' line");
      header_.end_line = file_.line_number();
      return std::move(header_);
    } else {
      return Error("unknown header line " + Quote(*line) +
                   " (allowed: format, comment, obj_info, element, property, end_header)");
    }
  }
}

Status HeaderParser::ParseFormat(FieldScanner& fields) {
  if (has_format_) return Error("second 'format' line");
  if (!header_.elements.empty()) return Error("'format' must come before the elements");
  std::string_view name = fields.Next();
  std::string_view version = fields.Next();
  if (name == "ascii") {
    header_.encoding = PlyEncoding::kAscii;
  } else if (name == "binary_little_endian") {
    header_.encoding = PlyEncoding::kBinaryLittleEndian;
  } else if (name == "binary_big_endian") {
    header_.encoding = PlyEncoding::kBinaryBigEndian;
  } else {
    return Error("unknown PLY format " + Quote(name) +
                 " (allowed: ascii, binary_little_endian, binary_big_endian)");
  }
  if (version != "1.0") {
    return Error("unsupported PLY version " + Quote(version) + " (allowed: 1.0)");
  }
  if (!fields.Next().empty()) return Error("extra fields after 'format " + std::string(name) + "'");
  has_format_ = true;
  return Status::Ok();
}

Status HeaderParser::ParseElement(FieldScanner& fields) {
  if (!has_format_) return Error("'element' before the 'format' line");
  PlyElement element;
  element.name = std::string(fields.Next());
  std::string_view count_field = fields.Next();
  std::optional<int64_t> count = ParseInt(count_field);
  if (element.name.empty() || !count.has_value() || *count < 0 || !fields.Next().empty()) {
    return Error(
        "malformed element line: expected 'element <name> <count>' with a count >= 0, "
        "saw count " +
        Quote(count_field));
  }
  if (!element_names_.insert(element.name).second) {
    return Error("second element named " + Quote(element.name));
  }
  std::unordered_set<std::string>().swap(property_names_);  // clear() would keep its buckets
  element.count = static_cast<uint64_t>(*count);
  element.header_line = file_.line_number();
  header_.elements.push_back(std::move(element));
  return Status::Ok();
}

Result<PlyScalar> HeaderParser::ParseType(std::string_view name) const {
  std::optional<PlyScalar> type = PlyScalarFromName(name);
  if (!type.has_value()) {
    return Error("unknown property type " + Quote(name) + " (allowed: " + kAllowedTypes + ")");
  }
  return *type;
}

Status HeaderParser::ParseProperty(FieldScanner& fields) {
  if (header_.elements.empty()) return Error("'property' before any 'element'");
  PlyProperty property;
  std::string_view type_name = fields.Next();
  if (type_name == "list") {
    PCM_ASSIGN_OR_RETURN(PlyScalar count_type, ParseType(fields.Next()));
    if (!PlyScalarIsInteger(count_type)) {
      return Error("list count type must be an integer type, saw a floating-point type");
    }
    property.list_count = count_type;
    type_name = fields.Next();
  }
  PCM_ASSIGN_OR_RETURN(property.type, ParseType(type_name));
  property.name = std::string(fields.Next());
  if (property.name.empty() || !fields.Next().empty()) {
    return Error(
        "malformed property line: expected 'property <type> <name>' or "
        "'property list <count type> <item type> <name>'");
  }
  PlyElement& element = header_.elements.back();
  if (!property_names_.insert(property.name).second) {
    return Error("second property named " + Quote(property.name) + " in element " +
                 Quote(element.name));
  }
  element.properties.push_back(std::move(property));
  return Status::Ok();
}

}  // namespace

Result<PlyHeader> ReadPlyHeader(FileReader& file) { return HeaderParser(file).Run(); }

}  // namespace pcm::io_internal
