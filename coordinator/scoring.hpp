#pragma once
/// From candidates to scores: every candidate is simulated in each of the run's scenarios (one job
/// per (candidate, scenario), so over DDS many workers serve one swarm), and each objective is
/// aggregated over the scenarios (mean, max or weighted sum).

#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/field_error.hpp"  // ExactNumber, AppendExactNumber
#include "config/run_setup.hpp"
#include "coordinator/evaluator.hpp"
#include "coordinator/objectives.hpp"
#include "coordinator/results/evaluations_csv.hpp"
#include "worker/episode_summary.hpp"

namespace dptune {

struct ScoredCandidate {
  std::vector<double> objectives;    ///< one per RunSetup::objectives, aggregated over scenarios
  std::vector<double> per_scenario;  ///< objectives[0]'s value in each scenario
  /// pruned when any scenario was (objectives[0] is then a lower bound, >= the candidate's bound,
  /// or +inf when another scenario failed); else the first scenario's failure; else ok.
  sim::EpisodeStatus status = sim::EpisodeStatus::kOk;
  bool cached = false;               ///< every job was answered by the cache
  int64_t rhs_evaluations = 0;       ///< of its jobs that were simulated (not cache hits)
  int episodes_pruned = 0;           ///< its jobs simulated that stopped at their bound
  std::string worker;                ///< who ran the first scenario
  /// Constraint violation summed over the scenarios (0 = feasible; sim/constraints.hpp).
  double violation = 0.0;
};

/// Deb's feasibility rules as the one number a single-objective swarm is told (it compares costs
/// with < only: personal, neighbourhood and global bests, islands, the stall rule): a feasible
/// candidate's objective as it is; an infeasible one's kInfeasibleCost * (1 + violation), above
/// every value an episode's integral reaches (its states are bounded by the divergence bound), so
/// a feasible candidate beats every infeasible one and two infeasible ones compare by violation
/// (violations closer than 1e-16 of 1 + v tie). A pruned candidate is +inf (it cannot beat its
/// particle's personal best: told +inf it changes nothing, docs/pruning.md); a failed one too.
/// Pruning stays exact: an infeasible personal best gives a bound no episode reaches.
inline constexpr double kInfeasibleCost = 1e100;
double SwarmCost(const ScoredCandidate& candidate);
/// Whether a swarm cost is an infeasible candidate's, and its violation.
bool IsInfeasibleCost(double swarm_cost);
double ViolationOfCost(double swarm_cost);

/// Evaluates candidates x scenarios through `evaluator` and aggregates. bounds (empty, or one per
/// candidate): candidate i's scenarios may stop once objectives[0] is sure to reach bounds[i]
/// (each scenario gets ScenarioBound; +inf: no pruning).
Expected<std::vector<ScoredCandidate>> ScoreCandidates(
    const RunSetup& setup, Evaluator& evaluator,
    const std::vector<std::vector<double>>& candidates, std::span<const double> bounds = {});

/// An objective over a candidate's scenarios as the run scores it: the one scenario's value, or
/// their aggregate (ObjectiveValue per scenario, then Aggregate with the scenarios' weights).
/// per_scenario, if given, receives the values per scenario.
double ScoreOverScenarios(Objective objective, Aggregation aggregation,
                          std::span<const EpisodeOutcome> evaluations,
                          std::span<const double> weights,
                          std::vector<double>* per_scenario = nullptr);

/// One gain set scored the way a run scores a candidate (issue 13, items 5 and 6): each case
/// simulated with its trajectory and step metrics, each objective aggregated as ScoreCandidates
/// does, so that `objectives` equals what `run` records for these gains, bit for bit.
struct CaseScore {
  std::string name;
  double weight = 1.0;
  EpisodeSummary summary;
  std::vector<double> objectives;  ///< one per Scoring::objectives, in this case
};
struct GainSetScore {
  std::vector<CaseScore> cases;
  std::vector<double> objectives;  ///< aggregated over the cases
  double cost() const { return objectives.front(); }
};

/// Simulates every scenario of `scoring` as given (the caller sets the gains on each episode).
GainSetScore ScoreGainSet(const Scoring& scoring);

/// [{"name", "weight", "cost" (the first objective), <objective name>: value ..., then
/// SummaryToJson's fields}] per case.
nlohmann::json CasesToJson(const GainSetScore& score, const Scoring& scoring);

/// What `simulate --json` prints for a config with several cases (and dptune.simulate returns):
/// {"cost", "objective", "aggregation", "objectives": {name: value}, "cases": CasesToJson}.
nlohmann::json GainSetScoreToJson(const GainSetScore& score, const Scoring& scoring);

/// Narrows `scoring` to the case called `name` (`simulate --case`); "" keeps every case. An unknown
/// name is refused, listing the cases of `source`.
Status SelectCase(const std::string& name, const std::string& source, Scoring& scoring);

/// The layout of this run's evaluations.csv (coordinator/results/evaluations_csv.hpp): its gains,
/// a cost column per case when it has several, a column per objective when it has several, the
/// violation when it is constrained.
results::EvaluationsCsv EvaluationsCsvOf(const RunSetup& setup);
/// A scored candidate as a row of it (views of `values` and `scored`, which must outlive it).
results::EvaluationRowView EvaluationRowOf(int iteration, size_t particle,
                                           const std::vector<double>& values,
                                           const ScoredCandidate& scored);

}  // namespace dptune
