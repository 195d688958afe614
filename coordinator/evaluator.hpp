#pragma once
/// The one evaluation seam between the optimiser and whatever runs the episodes (STYLE.md, after
/// pagmo2's bfe): in-process threads or DDS workers. Everything upstream is tested without DDS.

#include <limits>
#include <span>
#include <string>
#include <vector>

#include "common/status.hpp"
#include "worker/candidate.hpp"
#include "worker/sim/episode.hpp"

namespace dptune {

/// One episode to run: a candidate (the free gains' values in search-space order) in one of the
/// run's scenarios (RunSetup::scenarios; 0 when the run has one).
struct EvaluationJob {
  std::vector<double> values;
  int scenario = 0;
  /// The episode may stop (sim::EpisodeStatus::kPruned) once the running value of the run's
  /// objective reaches this (exact pruning, docs/pruning.md); +inf: run to the end.
  double cost_bound = std::numeric_limits<double>::infinity();
  /// The integral cost_bound applies to: the run's objective (a DDS worker takes it from the
  /// run's config, which says the same).
  sim::CostIntegral bound_on = sim::CostIntegral::kSquaredError;
};

class Evaluator {
 public:
  virtual ~Evaluator() = default;

  /// Evaluates a batch of jobs and returns one evaluation per job, in the input order. A failed
  /// episode is a result (status, +inf cost), not an error; an error Status means the evaluator
  /// cannot go on. A job with a finite cost_bound may come back pruned: its objective's value is
  /// then >= cost_bound (a lower bound of the full episode's).
  virtual Expected<std::vector<EpisodeOutcome>> Evaluate(
      std::span<const EvaluationJob> jobs) = 0;

  /// One line for logs and results: "in-process, 2 threads", "dds, 3 workers", ...
  virtual std::string Describe() const = 0;
};

}  // namespace dptune
