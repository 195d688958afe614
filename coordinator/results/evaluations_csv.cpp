#include "coordinator/results/evaluations_csv.hpp"

#include <charconv>
#include <limits>
#include <type_traits>
#include <utility>

#include "common/field_error.hpp"
#include "coordinator/results/csv_fields.hpp"

namespace dptune::results {
namespace {

constexpr sim::EpisodeStatus kStatuses[] = {
    sim::EpisodeStatus::kOk,           sim::EpisodeStatus::kDiverged,
    sim::EpisodeStatus::kNonFinite,    sim::EpisodeStatus::kStepSizeUnderflow,
    sim::EpisodeStatus::kTooManySteps, sim::EpisodeStatus::kPruned};

void AppendNumbers(std::string& out, std::span<const double> values) {
  for (double v : values) {
    out += ',';
    AppendExactNumber(out, v);
  }
}

// The fields of one line, and the reading of each (the column is named by the caller).
class Fields {
 public:
  explicit Fields(std::string_view line) : fields_(SplitFields(line)) {}
  size_t size() const { return fields_.size(); }
  std::string_view operator[](size_t i) const { return fields_[i]; }

  bool Number(size_t i, double& out) const { return ReadExactNumber(fields_[i], out); }
  template <typename Int>
  bool Integer(size_t i, Int& out) const {
    const std::string_view f = fields_[i];
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), out);
    if (ec != std::errc() || end != f.data() + f.size() || f.empty()) return false;
    if constexpr (std::is_signed_v<Int>) return out >= 0;
    return true;
  }

 private:
  std::vector<std::string_view> fields_;
};

}  // namespace

EvaluationsCsv::EvaluationsCsv(std::vector<std::string> gain_names,
                               std::vector<std::string> case_names,
                               std::vector<std::string> objective_names, bool constrained)
    : gain_names_(std::move(gain_names)),
      case_names_(std::move(case_names)),
      objective_names_(std::move(objective_names)),
      constrained_(constrained) {}

size_t EvaluationsCsv::columns() const {
  return 6 + gain_names_.size() + case_names_.size() + objective_names_.size() +
         (constrained_ ? 1 : 0);
}

std::string EvaluationsCsv::Header() const {
  std::string header = "iteration,particle";
  for (const std::string& n : gain_names_) header += "," + n;
  header += ",cost,status,cached,worker";
  for (const std::string& c : case_names_) header += ",cost_" + c;
  for (const std::string& o : objective_names_) header += "," + o;
  if (constrained_) header += ",violation";
  return header;
}

void EvaluationsCsv::AppendRow(std::string& out, const EvaluationRowView& r) const {
  out += std::to_string(r.iteration);
  out += ',';
  out += std::to_string(r.particle);
  AppendNumbers(out, r.gains);
  out += ',';
  AppendExactNumber(out, r.cost);
  out += ',';
  out += sim::ToString(r.status);
  out += r.cached ? ",1," : ",0,";
  out += r.worker;
  if (!case_names_.empty()) AppendNumbers(out, r.case_costs);
  if (!objective_names_.empty()) AppendNumbers(out, r.objectives);
  if (constrained_) {
    out += ',';
    AppendExactNumber(out, r.violation);
  }
  out += '\n';
}

Expected<EvaluationRow> EvaluationsCsv::ParseRow(std::string_view line) const {
  const Fields f(line);
  if (f.size() != columns()) {
    return InvalidArgument(std::to_string(f.size()) + " fields, the header has " +
                           std::to_string(columns()));
  }
  const auto bad = [&](size_t i, const std::string& column, const char* what) {
    return InvalidArgument(column + " = '" + std::string(f[i]) + "': " + what);
  };
  EvaluationRow r;
  if (!f.Integer(0, r.iteration)) return bad(0, "iteration", "not a non-negative integer");
  if (!f.Integer(1, r.particle)) return bad(1, "particle", "not a non-negative integer");
  size_t i = 2;
  r.gains.resize(gain_names_.size());
  for (size_t d = 0; d < gain_names_.size(); ++d, ++i) {
    if (!f.Number(i, r.gains[d])) return bad(i, gain_names_[d], "not a number");
  }
  if (!f.Number(i, r.cost)) return bad(i, "cost", "not a number");
  ++i;
  bool known = false;
  for (sim::EpisodeStatus s : kStatuses) {
    if (f[i] == sim::ToString(s)) {
      r.status = s;
      known = true;
    }
  }
  if (!known) return bad(i, "status", "not an episode status");
  ++i;
  if (f[i] != "0" && f[i] != "1") return bad(i, "cached", "not 0 or 1");
  r.cached = f[i] == "1";
  ++i;
  r.worker = std::string(f[i++]);
  r.case_costs.resize(case_names_.size());
  for (size_t c = 0; c < case_names_.size(); ++c, ++i) {
    if (!f.Number(i, r.case_costs[c])) return bad(i, "cost_" + case_names_[c], "not a number");
  }
  r.objectives.resize(objective_names_.size());
  for (size_t k = 0; k < objective_names_.size(); ++k, ++i) {
    if (!f.Number(i, r.objectives[k])) return bad(i, objective_names_[k], "not a number");
  }
  if (constrained_ && !f.Number(i, r.violation)) return bad(i, "violation", "not a number");
  return r;
}

}  // namespace dptune::results
