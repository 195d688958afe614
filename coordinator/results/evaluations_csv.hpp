#pragma once
// evaluations.csv, every candidate a run scored (README, "Use"): its columns, the writing of a row
// and the reading of one back, in one place. The columns:
//
//   iteration,particle,<gain names>,cost,status,cached,worker
//     [,cost_<case> for each case, when the run has several]
//     [,<objective> for each objective, when it has several]
//     [,violation, when it is constrained]
//
// Numbers are written exactly (the shortest text that reads back the same double, "inf" for a
// failed candidate), so that a row read back is the row written, bit for bit.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.hpp"
#include "worker/sim/episode.hpp"

namespace dptune::results {

/// One row as the run loop has it (views of its buffers: AppendRow copies nothing).
struct EvaluationRowView {
  int iteration = 0;
  size_t particle = 0;
  std::span<const double> gains;  ///< in search order
  /// The first objective aggregated over the cases; +inf for a failed candidate, a lower bound
  /// for a pruned one.
  double cost = 0.0;
  sim::EpisodeStatus status = sim::EpisodeStatus::kOk;
  bool cached = false;  ///< every episode of it was answered by the cache
  std::string_view worker;
  std::span<const double> case_costs;  ///< the first objective per case (runs of several cases)
  std::span<const double> objectives;  ///< each objective (multi-objective runs)
  double violation = 0.0;              ///< constrained runs
};

/// One row read back.
struct EvaluationRow {
  int iteration = 0;
  size_t particle = 0;
  std::vector<double> gains;
  double cost = 0.0;
  sim::EpisodeStatus status = sim::EpisodeStatus::kOk;
  bool cached = false;
  std::string worker;
  std::vector<double> case_costs;  ///< empty unless the run has several cases
  std::vector<double> objectives;  ///< empty unless the run has several objectives
  double violation = 0.0;          ///< 0 unless the run is constrained

  EvaluationRowView View() const {
    return {iteration, particle, gains, cost, status, cached, worker, case_costs, objectives,
            violation};
  }
};

/// The layout of one run's evaluations.csv.
class EvaluationsCsv {
 public:
  /// case_names: the run's cases when it has several (their cost columns), else empty;
  /// objective_names: its objectives when it has several, else empty.
  EvaluationsCsv(std::vector<std::string> gain_names, std::vector<std::string> case_names,
                 std::vector<std::string> objective_names, bool constrained);

  /// The header line, without its newline.
  std::string Header() const;
  /// Appends one row and its newline. The row's spans must have this layout's sizes.
  void AppendRow(std::string& out, const EvaluationRowView& row) const;
  /// Reads one line (without its newline). InvalidArgument saying which column is wrong.
  Expected<EvaluationRow> ParseRow(std::string_view line) const;

  size_t columns() const;

 private:
  std::vector<std::string> gain_names_;
  std::vector<std::string> case_names_;
  std::vector<std::string> objective_names_;
  bool constrained_;
};

}  // namespace dptune::results
