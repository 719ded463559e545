#include "core/io/text_fields.h"

#include <type_traits>

#include <fast_float/fast_float.h>

#include <charconv>
#include <system_error>

namespace pcm::io_internal {

std::string_view FieldScanner::Next() {
  size_t i = 0;
  while (i < rest_.size() && IsSeparator(rest_[i])) ++i;
  size_t j = i;
  while (j < rest_.size() && !IsSeparator(rest_[j])) ++j;
  std::string_view field = rest_.substr(i, j - i);
  rest_.remove_prefix(j);
  return field;
}

size_t FieldScanner::CountRest() {
  size_t n = 0;
  while (!Next().empty()) ++n;
  return n;
}

namespace {

template <typename T>
std::optional<T> ParseFloating(std::string_view field) {
  const char* first = field.data();
  const char* last = first + field.size();
  // fast_float (like std::from_chars) rejects a leading '+', which text formats allow.
  if (first != last && *first == '+') {
    ++first;
    if (first != last && *first == '-') return std::nullopt;
  }
  T value;
  fast_float::from_chars_result result = fast_float::from_chars(first, last, value);
  if (first == last || result.ptr != last) return std::nullopt;
  if (result.ec != std::errc() && result.ec != std::errc::result_out_of_range) return std::nullopt;
  return value;
}

}  // namespace

std::optional<float> ParseFloat(std::string_view field) { return ParseFloating<float>(field); }
std::optional<double> ParseDouble(std::string_view field) { return ParseFloating<double>(field); }

std::optional<int64_t> ParseInt(std::string_view field) {
  const char* first = field.data();
  const char* last = first + field.size();
  if (first != last && *first == '+') {
    ++first;
    if (first != last && *first == '-') return std::nullopt;
  }
  int64_t value = 0;
  std::from_chars_result result = std::from_chars(first, last, value);
  if (first == last || result.ec != std::errc() || result.ptr != last) return std::nullopt;
  return value;
}

namespace {

template <typename T>
FloatFields ParseFields(std::string_view line, bool commas_separate, std::span<T> out) {
  FloatFields result;
  FieldScanner scanner(line, commas_separate);
  for (std::string_view field = scanner.Next(); !field.empty(); field = scanner.Next()) {
    if (result.count < out.size()) {
      std::optional<T> value;
      if constexpr (std::is_same_v<T, float>) {
        value = ParseFloat(field);
      } else {
        value = ParseDouble(field);
      }
      if (value.has_value()) {
        out[result.count] = *value;
      } else if (result.bad.empty()) {
        result.bad = field;
        result.bad_column = result.count + 1;
      }
    }
    ++result.count;
  }
  return result;
}

}  // namespace

FloatFields ParseFloatFields(std::string_view line, bool commas_separate, std::span<float> out) {
  return ParseFields(line, commas_separate, out);
}

FloatFields ParseFloatFields(std::string_view line, bool commas_separate, std::span<double> out) {
  return ParseFields(line, commas_separate, out);
}

bool IsBlank(std::string_view line) { return TrimLeft(line).empty(); }

std::string_view TrimLeft(std::string_view line) {
  size_t i = 0;
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
  return line.substr(i);
}

Result<std::optional<std::string_view>> NextContentLine(FileReader& file, bool skip_hash_comments) {
  for (;;) {
    PCM_ASSIGN_OR_RETURN(std::optional<std::string_view> line, file.ReadLine());
    if (!line.has_value()) return line;
    std::string_view content = TrimLeft(*line);
    if (content.empty() || (skip_hash_comments && content[0] == '#')) continue;
    return line;
  }
}

}  // namespace pcm::io_internal
