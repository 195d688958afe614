#pragma once
/// Evaluating one candidate gain set: the unit of work of the optimiser, the same function in the
/// in-process evaluator and in a DDS worker.

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "worker/sim/episode.hpp"

namespace dptune {

/// The outcome of one episode: one candidate (gain set) in one scenario, what a worker sends back
/// for one job. (A candidate's score over every scenario is ScoredCandidate, coordinator/scoring.)
struct EpisodeOutcome {
  double cost = 0.0;  ///< ISE (a lower bound when pruned), +inf when the episode failed
  sim::EpisodeStatus status = sim::EpisodeStatus::kOk;
  double ise = 0.0;
  double iae = 0.0;
  double itae = 0.0;
  double effort = 0.0;
  int64_t rhs_evaluations = 0;
  /// The sum of the constraint violations (sim/constraints.hpp) of an episode that ran to its
  /// end; 0 = feasible (and when the spec has no constraints, or the episode was pruned/failed).
  double violation = 0.0;
  bool cached = false;     ///< answered from the evaluation cache, not simulated
  std::string worker;      ///< who simulated it ("local" in process)
};

/// The value of one of the integrals of an episode's outcome (whatever its status): of a
/// EpisodeOutcome, or of anything else that carries ise, iae, itae and effort (a Result's
/// entry).
template <typename Outcome>
double IntegralValue(const Outcome& outcome, sim::CostIntegral integral) {
  switch (integral) {
    case sim::CostIntegral::kSquaredError: return outcome.ise;
    case sim::CostIntegral::kAbsoluteError: return outcome.iae;
    case sim::CostIntegral::kTimeAbsoluteError: return outcome.itae;
    case sim::CostIntegral::kControlEffort: return outcome.effort;
  }
  return outcome.ise;
}

/// What a worker sends back of an episode's result.
EpisodeOutcome EvaluationOf(const sim::EpisodeResult& result);

/// When an episode may stop early: once the running value of `on` reaches `value` (exact pruning,
/// docs/pruning.md; +inf: run to the end).
struct CostBound {
  double value = std::numeric_limits<double>::infinity();
  sim::CostIntegral on = sim::CostIntegral::kSquaredError;
};

/// Sets names[i] = values[i] on the spec's gains and runs the episode (cost only; with
/// constraints, on a trajectory sampled every sim::kConstraintSampleS, and their violation).
/// Precondition: names are gain names and sizes match (validated at the edge).
EpisodeOutcome EvaluateCandidate(const sim::EpisodeSpec& base,
                                      std::span<const std::string> names,
                                      std::span<const double> values, const CostBound& bound = {});

/// One candidate of EvaluateCandidates: its scenario's spec, its gain values, its bound.
struct CandidateJob {
  const sim::EpisodeSpec* base = nullptr;  ///< not null
  std::span<const double> values;
  CostBound bound;
};

/// out[i] = EvaluateCandidate(*jobs[i].base, names, jobs[i].values, jobs[i].bound), bit for bit,
/// with the episodes that can run in SIMD lanes run sim::EpisodeLanes() at a time
/// (sim/episode_batch.hpp): how a thread evaluates several jobs.
std::vector<EpisodeOutcome> EvaluateCandidates(std::span<const std::string> names,
                                               std::span<const CandidateJob> jobs);

/// How many jobs one thread takes at a time from `jobs` jobs on `threads` threads: enough to
/// keep the lanes full while a job ends early (twice the lanes), no more than its share.
size_t CandidateGroupSize(size_t jobs, size_t threads);

/// The episode of `spec` as a constrained candidate's is run (recorded on the
/// sim::kConstraintSampleS grid) and its constraint measures: what the results report for a gain
/// set, the same bits the search saw. Empty when the spec has no constraints or the episode did
/// not run to its end.
std::vector<sim::ConstraintValue> MeasureCandidateConstraints(const sim::EpisodeSpec& spec);

}  // namespace dptune
