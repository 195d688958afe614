#include "report/csv_table.hpp"

#include <cmath>
#include <string_view>

#include "common/files.hpp"
#include "coordinator/results/csv_fields.hpp"

namespace dptune::report {

using results::ReadExactNumber;
using results::SplitFields;

Expected<CsvTable> CsvTable::Parse(const std::string& text, const std::string& name) {
  CsvTable table;
  table.name_ = name;
  table.text_ = std::make_shared<const std::string>(text);
  const std::string& owned = *table.text_;
  size_t pos = 0;
  size_t line_number = 0;
  while (pos < owned.size()) {
    size_t end = owned.find('\n', pos);
    if (end == std::string::npos) end = owned.size();
    std::string_view line(owned.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = SplitFields(line);
    if (table.header_.empty()) {
      for (std::string_view f : fields) table.header_.emplace_back(f);
      table.columns_.resize(fields.size());
      continue;
    }
    if (fields.size() != table.header_.size()) {
      return InvalidArgument(name + ":" + std::to_string(line_number) + ": " +
                             std::to_string(fields.size()) + " fields, the header has " +
                             std::to_string(table.header_.size()));
    }
    for (size_t i = 0; i < fields.size(); ++i) table.columns_[i].emplace_back(fields[i]);
    ++table.rows_;
  }
  if (table.header_.empty()) return InvalidArgument(name + ": empty (no header line)");
  return table;
}

Expected<CsvTable> CsvTable::Read(const std::string& path) {
  auto text = ReadFile(path);
  if (!text.ok()) return text.status();
  return Parse(*text, path);
}

int CsvTable::Index(const std::string& column) const {
  for (size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == column) return static_cast<int>(i);
  }
  return -1;
}

bool CsvTable::Has(const std::string& column) const { return Index(column) >= 0; }

Expected<std::vector<double>> CsvTable::Numbers(const std::string& column) const {
  const int i = Index(column);
  if (i < 0) return InvalidArgument(name_ + ": no column '" + column + "'");
  std::vector<double> out;
  out.reserve(rows_);
  for (std::string_view field : columns_[static_cast<size_t>(i)]) {
    double v = 0.0;
    out.push_back(ReadExactNumber(field, v) ? v : std::nan(""));
  }
  return out;
}

Expected<std::vector<std::string>> CsvTable::Strings(const std::string& column) const {
  const int i = Index(column);
  if (i < 0) return InvalidArgument(name_ + ": no column '" + column + "'");
  const auto& fields = columns_[static_cast<size_t>(i)];
  return std::vector<std::string>(fields.begin(), fields.end());
}

}  // namespace dptune::report
