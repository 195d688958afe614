#pragma once
/// Reads the results directory's CSV files (our own: a header line, comma-separated fields, no
/// quoting) into columns.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.hpp"

namespace dptune::report {

class CsvTable {
 public:
  /// Parses CSV text. Fails (naming the line) on a row whose field count differs from the header.
  static Expected<CsvTable> Parse(const std::string& text, const std::string& name);
  static Expected<CsvTable> Read(const std::string& path);

  const std::vector<std::string>& header() const { return header_; }
  size_t rows() const { return rows_; }
  bool Has(const std::string& column) const;

  /// A column as numbers (strtod; an unparsable field is NaN). Fails for an unknown column.
  Expected<std::vector<double>> Numbers(const std::string& column) const;
  /// A column as the text in the file.
  Expected<std::vector<std::string>> Strings(const std::string& column) const;

 private:
  int Index(const std::string& column) const;

  std::string name_;
  std::vector<std::string> header_;
  std::shared_ptr<const std::string> text_;  ///< the fields below point into it
  std::vector<std::vector<std::string_view>> columns_;
  size_t rows_ = 0;
};

}  // namespace dptune::report
