#pragma once
/// history.csv, one row per iteration (README, "Use": the results files):
///
///   iteration,best_cost,mean_cost,evaluations,cache_hits[,island<j>_best_cost...],elapsed_s
///     [,front_size]
///
/// island<j>_best_cost: each island's best after the iteration (its migrants included), with
/// more than one island; front_size: the Pareto front's size, for a multi-objective run (whose
/// best_cost is the front's lowest first objective). Costs are the shortest text that reads back
/// exactly ("inf": none feasible yet; "nan": no candidate's mean).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace dptune::results {

struct HistoryRow {
  int iteration = 0;
  double best_cost = 0.0;
  double mean_cost = 0.0;
  int64_t evaluations = 0;
  int64_t cache_hits = 0;
  std::vector<double> island_best_costs;  ///< one per island when the layout has islands
  double elapsed_s = 0.0;
  std::optional<int64_t> front_size;      ///< when the layout has the column
};

class HistoryCsv {
 public:
  /// islands: the run's island count (columns only for > 1); front_size: the column is there.
  HistoryCsv(int islands, bool front_size) : islands_(islands), front_size_(front_size) {}

  std::string Header() const;
  /// Appends the row's line (with its '\n'). A row of another layout (island count, front
  /// size) is the caller's bug: checked.
  void AppendRow(std::string& out, const HistoryRow& row) const;

 private:
  int islands_;
  bool front_size_;
};

}  // namespace dptune::results
