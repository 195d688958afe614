#pragma once
/// Evaluating one candidate gain set: the unit of work of the optimiser, the same function in the
/// in-process evaluator and in a DDS worker.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "worker/sim/episode.hpp"

namespace dptune {

/// The outcome of one candidate's episode (what a worker sends back).
struct CandidateEvaluation {
  double cost = 0.0;  ///< ISE, +inf when the episode failed
  sim::EpisodeStatus status = sim::EpisodeStatus::kOk;
  double ise = 0.0;
  double iae = 0.0;
  double itae = 0.0;
  double effort = 0.0;
  int64_t rhs_evaluations = 0;
  bool cached = false;     ///< answered from the evaluation cache, not simulated
  std::string worker;      ///< who simulated it ("local" in process)
};

/// What a worker sends back of an episode's result.
CandidateEvaluation EvaluationOf(const sim::EpisodeResult& result);

/// Sets names[i] = values[i] on the spec's gains and runs the episode (cost only, no trajectory).
/// Precondition: names are gain names and sizes match (validated at the edge).
CandidateEvaluation EvaluateCandidate(const sim::EpisodeSpec& base,
                                      std::span<const std::string> names,
                                      std::span<const double> values);

}  // namespace dptune
