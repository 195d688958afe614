#pragma once
// What every reader of coordinator/results/ needs of our own CSV files (a header line,
// comma-separated fields, no quoting): a line's fields, and a number read back exactly.

#include <charconv>
#include <string_view>
#include <system_error>
#include <vector>

namespace dptune::results {

/// The comma-separated fields of `line`, as views into it: "a,b" is two fields, "a," too, "" one.
inline std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  for (size_t start = 0;;) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

/// The whole of `text` as a decimal number, as ExactNumber writes it ("inf" and "nan" included):
/// false for anything else (empty, trailing characters, hexadecimal).
inline bool ReadExactNumber(std::string_view text, double& out) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && ec == std::errc() && end == text.data() + text.size();
}

}  // namespace dptune::results
