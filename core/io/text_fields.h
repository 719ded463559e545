// Private to core/io: splitting text lines into fields and parsing numbers (fast_float for
// floating point, std::from_chars for integers). Locale-independent and allocation-free.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "core/base/status.h"
#include "core/io/file_reader.h"

namespace pcm::io_internal {

// Yields the fields of one line, separated by spaces and tabs (and commas when asked).
class FieldScanner {
 public:
  FieldScanner(std::string_view line, bool commas_separate)
      : rest_(line), commas_(commas_separate) {}
  // The next field, or an empty view when the line has no more.
  std::string_view Next();
  // Number of fields left (consumes them).
  size_t CountRest();

 private:
  bool IsSeparator(char c) const {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || (commas_ && c == ',');
  }
  std::string_view rest_;
  bool commas_;
};

// The whole field as a float (decimal or scientific, optional sign, also "nan" and "inf"), or
// nullopt when it is not a number. Out-of-range values become infinite.
std::optional<float> ParseFloat(std::string_view field);
std::optional<double> ParseDouble(std::string_view field);
// The whole field as a decimal integer, or nullopt.
std::optional<int64_t> ParseInt(std::string_view field);

// The numbers on one line: all fields are counted; the first out.size() are parsed into out.
struct FloatFields {
  size_t count = 0;       // fields on the line
  std::string_view bad;   // the first field (within out.size()) that is not a number
  size_t bad_column = 0;  // its 1-based column, when bad is set
};
FloatFields ParseFloatFields(std::string_view line, bool commas_separate, std::span<float> out);
FloatFields ParseFloatFields(std::string_view line, bool commas_separate, std::span<double> out);

// True for a line with nothing but whitespace.
bool IsBlank(std::string_view line);
// The line without leading whitespace.
std::string_view TrimLeft(std::string_view line);

// The next line that is not blank (nor, when skip_hash_comments, a line whose first non-blank
// character is '#'), or nullopt at the end of the file.
Result<std::optional<std::string_view>> NextContentLine(FileReader& file, bool skip_hash_comments);

}  // namespace pcm::io_internal
