#pragma once
/// What the run loop (coordinator/tuning_run.cpp) asks of an optimiser: the next iteration's
/// candidates, their scores told back, where the search stands, its state for the checkpoint and
/// its conclusion at the end. One loop drives every kind: the single-objective PSO (one swarm or
/// islands) and MOPSO (cost.objectives lists two or more). A new optimiser is one more
/// implementation, made by MakeRunOptimizer from the run's config and restored from its own
/// member of the checkpoint.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "checkpoint.pb.h"
#include "common/status.hpp"
#include "coordinator/pso/pareto.hpp"
#include "coordinator/pso/islands.hpp"
#include "coordinator/results/best_record.hpp"
#include "coordinator/results/history_csv.hpp"
#include "coordinator/results/results_dir.hpp"
#include "config/run_setup.hpp"
#include "coordinator/scoring.hpp"

namespace dptune {

/// One iteration as the optimiser sees it after Tell (history.csv, the progress line).
struct IterationSummary {
  double best_cost = 0.0;  ///< history.csv's: as outputs show it (+inf: nothing feasible yet)
  double best_cost_now = 0.0;  ///< the progress line's: the optimiser's best as it stands
  double mean_cost = 0.0;  ///< NaN: no candidate counts
  std::vector<double> island_best_costs;  ///< with islands: each island's best
  std::optional<int64_t> front_size;      ///< multi-objective: the front's size
  std::vector<double> best_position;      ///< single-objective: the best so far (else empty)
};

/// The optimiser's conclusion: what best.json says of the best.
struct OptimizerBest {
  std::vector<double> position;  ///< empty: no best (nothing told, or an empty front)
  double cost = 0.0;             ///< as outputs show it (+inf: none feasible)
  double violation = 0.0;        ///< an infeasible best's total violation (0: feasible)
};

class RunOptimizer {
 public:
  virtual ~RunOptimizer() = default;

  /// Iterations told so far.
  virtual int iteration() const = 0;
  virtual int max_iterations() const = 0;
  /// Candidates per iteration.
  virtual int candidates_per_iteration() const = 0;
  /// The stop rule met before the next iteration (kNone: go on). elapsed_s: the run's time.
  virtual pso::StopReason CheckStop(double elapsed_s) const = 0;

  /// The next iteration's candidates.
  virtual std::vector<std::vector<double>> Ask() = 0;
  /// Each candidate's exact pruning bound (the cost at and above which it cannot change the
  /// search: docs/pruning.md), or empty when this optimiser cannot prune.
  virtual std::vector<double> PruneBounds() const = 0;
  /// The scores of Ask()'s candidates, in order.
  virtual IterationSummary Tell(const std::vector<ScoredCandidate>& scored) = 0;

  /// "best ISE", "front's lowest ISE": what IterationSummary::best_cost is, for the progress line.
  virtual std::string BestCostLabel() const = 0;
  /// history.csv's layout (its columns for islands or the front).
  virtual results::HistoryCsv History() const = 0;
  /// Its state into the checkpoint (Checkpoint.swarm + more_islands, or Checkpoint.mopso).
  virtual void SaveState(pb::Checkpoint* checkpoint) const = 0;

  /// The best as best.json gives it.
  virtual OptimizerBest Best() const = 0;
  /// What else the end of a run writes: pareto.csv, best.json's front fields. `dir` is the
  /// results directory.
  virtual Status Conclude(results::ResultsDir& dir, results::BestRecord& best) const = 0;
  /// The Pareto front's size and lowest first objective (TuningResult), when there is one.
  virtual std::optional<std::pair<int, double>> Front() const = 0;
};

/// A fresh optimiser of the config's kind.
Expected<std::unique_ptr<RunOptimizer>> MakeRunOptimizer(const RunSetup& setup);
/// The optimiser of a checkpoint (its kind's member, checked: InvalidArgument "... checkpoint:
/// ..." when it does not fit the config). The checkpoint's kind must be the config's (checked by
/// the caller, which names the file).
Expected<std::unique_ptr<RunOptimizer>> RestoreRunOptimizer(const RunSetup& setup,
                                                            const pb::Checkpoint& checkpoint);

}  // namespace dptune
