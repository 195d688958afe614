#include "coordinator/results/pareto_csv.hpp"

#include <sstream>

#include "common/field_error.hpp"
#include "common/files.hpp"
#include "coordinator/results/csv_fields.hpp"

namespace dptune::results {

std::string ParetoCsvText(const ParetoFront& front) {
  std::string text = "index";
  for (const std::string& n : front.gain_names) text += "," + n;
  for (const std::string& o : front.objective_names) text += "," + o;
  text += "\n";
  for (size_t i = 0; i < front.members.size(); ++i) {
    text += std::to_string(i);
    for (double v : front.members[i].gains) {
      text += ',';
      AppendExactNumber(text, v);
    }
    for (double v : front.members[i].objectives) {
      text += ',';
      AppendExactNumber(text, v);
    }
    text += "\n";
  }
  return text;
}

Expected<ParetoFront> ReadParetoCsv(const std::string& path,
                                    const std::vector<std::string>& objectives) {
  auto text = ReadFile(path);
  if (!text.ok()) return InvalidArgument(path + ": cannot read");
  std::istringstream in(*text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::string_view f : SplitFields(line)) header.emplace_back(f);
  const size_t k = objectives.size();
  if (header.size() < k + 2 || header[0] != "index") {
    return InvalidArgument(path + ":1: not the header of a front of " + std::to_string(k) +
                           " objectives: " + line);
  }
  ParetoFront front;
  front.gain_names.assign(header.begin() + 1, header.end() - static_cast<long>(k));
  front.objective_names.assign(header.end() - static_cast<long>(k), header.end());
  if (front.objective_names != objectives) {
    return InvalidArgument(path + ":1: its objective columns are not best.json's objectives (" +
                           line + ")");
  }
  for (int row = 2; std::getline(in, line); ++row) {
    const std::vector<std::string_view> f = SplitFields(line);
    const std::string at = path + ":" + std::to_string(row) + ": ";
    if (f.size() != header.size()) {
      return InvalidArgument(at + std::to_string(f.size()) + " fields, the header has " +
                             std::to_string(header.size()));
    }
    ParetoMember m;
    for (size_t c = 1; c < f.size(); ++c) {
      double v = 0.0;
      if (!ReadExactNumber(f[c], v)) {
        return InvalidArgument(at + header[c] + " = '" + std::string(f[c]) + "': not a number");
      }
      (c <= front.gain_names.size() ? m.gains : m.objectives).push_back(v);
    }
    front.members.push_back(std::move(m));
  }
  return front;
}

}  // namespace dptune::results
