#include "core/io/ply_records.h"

#include <algorithm>

#include "core/io/io_errors.h"
#include "core/io/text_fields.h"

namespace pcm::io_internal {

Status TruncatedAt(const FileReader& file, const std::string& what) {
  return ByteError(file.path(), file.offset(), "truncated: " + what);
}

Result<std::optional<uint64_t>> ReadBinaryListCount(FileReader& file, PlyScalar type, bool swap,
                                                    std::string_view property) {
  size_t size = PlyScalarSize(type);
  PCM_RETURN_IF_ERROR(file.Fill(size));
  if (file.available() < size) return std::optional<uint64_t>();
  double count = LoadScalar(file.data(), type, swap);
  if (count < 0) {
    return ByteError(file.path(), file.offset(),
                     "negative count " + std::to_string(static_cast<int64_t>(count)) +
                         " for list property " + Quote(property));
  }
  file.Consume(size);
  return std::optional<uint64_t>(static_cast<uint64_t>(count));
}

Result<bool> SkipBinaryListItems(FileReader& file, PlyScalar item_type, uint64_t count) {
  uint64_t bytes = count * PlyScalarSize(item_type);  // count < 2^32, so no overflow
  PCM_ASSIGN_OR_RETURN(uint64_t skipped, file.Skip(bytes));
  return skipped == bytes;
}

namespace {

std::string RecordsRead(const PlyElement& element, uint64_t done) {
  return "the file ends after " + std::to_string(done) + " of " + std::to_string(element.count) +
         " declared " + Quote(element.name) + " records";
}

// The smallest binary record of `element`: its scalars and its lists' counts, no list items.
uint64_t MinBinaryRecordSize(const PlyElement& element) {
  uint64_t size = 0;
  for (const PlyProperty& property : element.properties) {
    size += PlyScalarSize(property.is_list() ? *property.list_count : property.type);
  }
  return size;
}

std::string Bytes(uint64_t n) { return std::to_string(n) + (n == 1 ? " byte" : " bytes"); }

Status SkipAscii(FileReader& file, const PlyElement& element) {
  for (uint64_t i = 0; i < element.count; ++i) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextContentLine(file, false));
    if (!line.has_value()) {
      return LineError(file.path(), file.line_number(), "truncated: " + RecordsRead(element, i));
    }
  }
  return Status::Ok();
}

Status SkipBinaryRecord(FileReader& file, const PlyElement& element, bool swap, uint64_t index) {
  for (const PlyProperty& property : element.properties) {
    bool complete = false;
    if (property.is_list()) {
      PCM_ASSIGN_OR_RETURN(std::optional<uint64_t> count,
                           ReadBinaryListCount(file, *property.list_count, swap, property.name));
      if (count.has_value()) {
        PCM_ASSIGN_OR_RETURN(complete, SkipBinaryListItems(file, property.type, *count));
      }
    } else {
      PCM_ASSIGN_OR_RETURN(uint64_t skipped, file.Skip(PlyScalarSize(property.type)));
      complete = skipped == PlyScalarSize(property.type);
    }
    if (!complete) return TruncatedAt(file, RecordsRead(element, index));
  }
  return Status::Ok();
}

}  // namespace

Status SkipPlyElement(FileReader& file, const PlyHeader& header, const PlyElement& element) {
  if (header.encoding == PlyEncoding::kAscii) return SkipAscii(file, element);
  std::optional<size_t> record_size = element.FixedRecordSize();
  if (!record_size.has_value()) {
    for (uint64_t i = 0; i < element.count; ++i) {
      PCM_RETURN_IF_ERROR(SkipBinaryRecord(file, element, header.NeedsSwap(), i));
    }
    return Status::Ok();
  }
  if (*record_size != 0 && element.count > UINT64_MAX / *record_size) {
    return TruncatedAt(file, RecordsRead(element, 0));
  }
  uint64_t bytes = element.count * *record_size;
  PCM_ASSIGN_OR_RETURN(uint64_t skipped, file.Skip(bytes));
  if (skipped < bytes) {
    return TruncatedAt(file, RecordsRead(element, skipped / std::max<size_t>(*record_size, 1)));
  }
  return Status::Ok();
}

Status CheckPlyBodySize(const FileReader& file, const PlyHeader& header, size_t end) {
  if (!file.size().has_value()) return Status::Ok();
  const uint64_t size = *file.size();
  const uint64_t body = file.RemainingBound();
  const bool ascii = header.encoding == PlyEncoding::kAscii;
  bool exact = !ascii;             // every element so far has fixed-size binary records
  uint64_t start = file.offset();  // where element e starts, while exact
  for (size_t e = 0; e < end && e < header.elements.size(); ++e) {
    const PlyElement& element = header.elements[e];
    const std::optional<size_t> fixed = ascii ? std::nullopt : element.FixedRecordSize();
    exact = exact && fixed.has_value();
    const uint64_t record = ascii ? 2 : fixed.value_or(MinBinaryRecordSize(element));
    if (record == 0) continue;
    const std::string declared =
        std::to_string(element.count) + " declared " +
        (element.name == "vertex" ? std::string("points") : Quote(element.name) + " records");
    const std::string records = (exact ? "records of " : "records of at least ") + Bytes(record) +
                                ", element " + Quote(element.name) + " on header line " +
                                std::to_string(element.header_line);
    if (exact) {
      const uint64_t whole = (size - start) / record;
      if (element.count <= whole) {
        start += element.count * record;
        continue;
      }
      return ByteError(file.path(), start + whole * record,
                       "truncated: the file ends after " + std::to_string(whole) + " of " +
                           declared + " (" + records + "; the file has " + Bytes(size - start) +
                           " from its first record)");
    }
    // The last ascii line needs no "\n".
    if (element.count <= (ascii ? body + 1 : body) / record) continue;
    if (ascii) {
      return LineError(file.path(), element.header_line,
                       "truncated: element " + Quote(element.name) + " declares " +
                           std::to_string(element.count) + " records, lines of at least " +
                           Bytes(record) + ", more than the " + Bytes(body) +
                           " after the header hold (the file ends at byte " + std::to_string(size) +
                           ")");
    }
    return ByteError(file.path(), size,
                     "truncated: the file ends here, " + Bytes(body) +
                         " after the header, too few for the " + declared + " (" + records + ")");
  }
  return Status::Ok();
}

Status CheckNothingFollows(FileReader& file, const PlyHeader& header, const std::string& after) {
  if (header.encoding == PlyEncoding::kAscii) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, NextContentLine(file, false));
    if (!line.has_value()) return Status::Ok();
    return LineError(file.path(), file.line_number(),
                     "trailing data after " + after + ": " + Quote(*line));
  }
  PCM_ASSIGN_OR_RETURN(bool at_end, file.AtEnd());
  if (at_end) return Status::Ok();
  uint64_t offset = file.offset();
  std::string bytes = "bytes";
  if (file.size().has_value() && *file.size() > offset) {
    uint64_t count = *file.size() - offset;
    bytes = std::to_string(count) + (count == 1 ? " byte" : " bytes");
  }
  return ByteError(file.path(), offset, "trailing data: " + bytes + " after " + after);
}

}  // namespace pcm::io_internal
