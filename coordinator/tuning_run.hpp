#pragma once
/// A whole tuning run over any Evaluator: one ask/evaluate/tell loop over any optimiser
/// (run_optimizer.hpp: PSO, islands, MOPSO), the stop rules, the checkpoint after every
/// iteration and the results directory (results/results_dir.hpp writes it).
///
/// Results directory (DIR):
///   config.textproto   the run's config (seed applied): what --resume reads back
///   checkpoint.textproto  swarm state after the last iteration (protobuf text format, written
///                      atomically, sealed by a checksum line: results/checkpoint_file.hpp;
///                      Checkpoint.swarm, or Checkpoint.mopso for a multi-objective run; an
///                      older dptune named it checkpoint.pb, which a resume still reads)
///   history.csv        iteration, best_cost, mean_cost, evaluations, cache_hits, elapsed_s
///                      (results/history_csv.hpp: the island and front columns)
///   evaluations.csv    iteration, particle, <gains>, cost, status, cached, worker
///   best.json          run_id, cost, gains, iterations, evaluations, cache_hits, stop_reason,
///                      seed, elapsed_s, ...
///   metrics.json       {"baseline": ..., "best": ...} as `dptune simulate --json` prints them
///   trajectory_baseline.csv, trajectory_best.csv   (0.1 s grid, same columns as simulate's)
///   pareto.csv         multi-objective runs: the front (index, <gains>, <objectives>)

#include <atomic>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "checkpoint.pb.h"
#include "coordinator/evaluator.hpp"
#include "coordinator/pso/swarm.hpp"
#include "config/run_setup.hpp"

namespace dptune {

/// What the loop reports after each iteration (progress lines, RunStatus over DDS).
struct IterationReport {
  std::string run_id;
  int iteration = 0;
  int max_iterations = 0;
  double best_cost = 0.0;
  /// What best_cost is, for the progress line: "best ISE", or for a multi-objective run "front's
  /// lowest ISE" (issue 13, item 11).
  std::string cost_label = "best";
  double mean_cost = 0.0;
  std::vector<double> best_position;
  const std::vector<std::string>* names = nullptr;
  // The counters (README, "Counters"): candidate evaluations (candidates scored, each once);
  // episodes (candidate evaluations x cases); cache hits (episodes the cache answered); episodes
  // simulated (episodes - cache hits).
  int64_t evaluations = 0;  ///< candidate evaluations
  int64_t episodes = 0;
  int64_t cache_hits = 0;
  int64_t simulated = 0;
  double elapsed_s = 0.0;
  double evaluations_per_s = 0.0;  ///< candidate evaluations per second of this process
  /// Episodes simulated per second since this process's first iteration ended (the first
  /// iteration alone until then): waiting for workers before the first results is not counted.
  double simulated_per_s = 0.0;
  bool finished = false;
};

struct TuningResult {
  std::string run_id;
  double best_cost = 0.0;
  std::vector<double> best_position;
  std::vector<std::string> names;
  int iterations = 0;
  int64_t evaluations = 0;  ///< candidate evaluations (cache hits included)
  int64_t episodes = 0;     ///< candidate evaluations x cases
  int64_t cache_hits = 0;   ///< episodes the cache answered
  int64_t rhs_evaluations = 0;  ///< of the episodes simulated (cache hits cost none)
  int64_t episodes_pruned = 0;  ///< episodes simulated that stopped at their cost bound
  pso::StopReason stop_reason = pso::StopReason::kNone;
  std::string stop_detail;  ///< e.g. "interrupted" when stopped by a signal
  uint64_t seed = 0;
  double elapsed_s = 0.0;
  std::string evaluator;
  std::vector<GainAtBound> at_bounds;  ///< best_position's gains on a search bound
  /// The best's cost per case (name, first objective), filled when the run finishes.
  std::vector<std::pair<std::string, double>> best_cases;
  /// Stop criteria that resumes changed, oldest first (best.json "stop_criteria_changes").
  std::vector<StopCriterionChange> stop_criteria_changes;
  /// An infeasible best's total violation (no candidate was feasible); 0 = a feasible best.
  double best_violation = 0.0;
  /// best.json "constraints" (constrained runs, when finished): feasible, violation and each
  /// case's measures of the best.
  nlohmann::json constraints;
  std::string objective = "ISE";    ///< the (first) objective, as the config spells it
  int front_size = 0;               ///< multi-objective: members of the Pareto front
  double front_lowest_first = 0.0;  ///< multi-objective: the front's lowest first objective

  /// What best_cost is (issue 13, item 11): "best ISE", or for a multi-objective run "ISE of the
  /// front's pick (equal weights)".
  std::string CostLabel() const {
    return front_size > 0 ? objective + " of the front's pick (equal weights)"
                          : "best " + objective;
  }
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void OnIteration(const IterationReport& report) = 0;
};

struct TuningRunOptions {
  std::string run_id;
  std::string output_dir;
  /// Continue from output_dir/checkpoint.textproto (the directory of an interrupted run; an
  /// older dptune's checkpoint.pb when that is all there is).
  bool resume = false;
  /// Write metrics.json and the trajectories of the best and baseline gains at the end.
  bool final_metrics = true;
  /// Set (e.g. by a signal handler) to stop after the current iteration with a final checkpoint.
  const std::atomic<bool>* stop_requested = nullptr;
};

/// Reads DIR/checkpoint.textproto (or an older run's DIR/checkpoint.pb, ResultsDir::
/// CheckpointPathIn) and checks it whole: its seal holds (checkpoint_file.hpp), it parses
/// and is complete, it is of the run's
/// kind (a single-objective `swarm` or a multi-objective `mopso` state, as setup.multi_objective()
/// asks), belongs to this config, its evaluation count agrees with its iterations, and the swarm
/// restores. Otherwise InvalidArgument (exit 2) naming the file and what is wrong: a refused
/// checkpoint is never half-used. (RunTuning's resume, of both kinds, and `coordinator --resume`
/// use it.)
Expected<pb::Checkpoint> LoadCheckpoint(const std::string& dir, const RunSetup& setup);
/// The same checks on the bytes of a checkpoint file (path only names it in messages).
Expected<pb::Checkpoint> CheckCheckpointFile(std::string_view file, const std::string& path,
                                             const RunSetup& setup);

/// The first file of a run's results that `dir` holds (checkpoint.textproto, checkpoint.pb,
/// history.csv, evaluations.csv, best.json), or nullptr: a new run there would overwrite them,
/// so `run` asks for --resume or --force (and dptune.run for resume= or force=True).
const char* RunResultsFileIn(const std::string& dir);

/// A fresh run id: "YYYYMMDD-HHMMSS-xxxx" (UTC, 4 random hex digits).
std::string NewRunId();

/// Runs the optimisation to a stop rule. Writes the results directory as described above.
Expected<TuningResult> RunTuning(const RunSetup& setup, Evaluator& evaluator,
                                 const TuningRunOptions& options, RunObserver* observer);

/// Concludes a run that stopped inside an iteration (a signal while no worker could take its
/// tasks): from DIR's checkpoint (the last whole iteration) it writes best.json (state
/// "interrupted", stop_detail "interrupted") and, for a multi-objective run, pareto.csv; no final
/// metrics. The CSVs stay as they are (they end with the checkpoint's iteration). `evaluator`
/// only names the run's evaluator in best.json, as RunTuning would.
Expected<TuningResult> ConcludeInterruptedRun(const RunSetup& setup, Evaluator& evaluator,
                                              const TuningRunOptions& options);

/// Observers in sequence.
class ObserverList final : public RunObserver {
 public:
  void Add(RunObserver* observer) { observers_.push_back(observer); }
  void OnIteration(const IterationReport& report) override {
    for (RunObserver* o : observers_) o->OnIteration(report);
  }

 private:
  std::vector<RunObserver*> observers_;
};

}  // namespace dptune
