#include "coordinator/results/history_csv.hpp"

#include "common/check.hpp"
#include "common/field_error.hpp"

namespace dptune::results {

std::string HistoryCsv::Header() const {
  std::string header = "iteration,best_cost,mean_cost,evaluations,cache_hits";
  if (islands_ > 1) {
    for (int j = 0; j < islands_; ++j) header += ",island" + std::to_string(j) + "_best_cost";
  }
  header += ",elapsed_s";
  if (front_size_) header += ",front_size";
  return header;
}

void HistoryCsv::AppendRow(std::string& out, const HistoryRow& row) const {
  DPTUNE_CHECK(row.island_best_costs.size() == (islands_ > 1 ? static_cast<size_t>(islands_) : 0u));
  DPTUNE_CHECK(row.front_size.has_value() == front_size_);
  out += std::to_string(row.iteration);
  out += ',';
  AppendExactNumber(out, row.best_cost);
  out += ',';
  AppendExactNumber(out, row.mean_cost);
  out += ',' + std::to_string(row.evaluations) + ',' + std::to_string(row.cache_hits);
  for (double cost : row.island_best_costs) {
    out += ',';
    AppendExactNumber(out, cost);
  }
  out += ',';
  AppendExactNumber(out, row.elapsed_s);
  if (row.front_size) out += ',' + std::to_string(*row.front_size);
  out += '\n';
}

}  // namespace dptune::results
