#include "worker/candidate.hpp"

#include "worker/sim/gains.hpp"

namespace dptune {

EpisodeOutcome EvaluateCandidate(const sim::EpisodeSpec& base,
                                      std::span<const std::string> names,
                                      std::span<const double> values, const CostBound& bound) {
  sim::EpisodeSpec spec = base;
  sim::SetGains(spec.controller.gains, names, values);
  sim::EpisodeOptions options;
  options.cost_bound = bound.value;
  options.bound_on = bound.on;
  if (spec.constraints.empty()) return EvaluationOf(sim::RunEpisode(spec, options));
  // Recording samples the dense output; it does not change the steps, so the costs are the
  // unconstrained episode's bits.
  options.record_trajectory = true;
  options.sample_interval_s = sim::kConstraintSampleS;
  const sim::EpisodeResult result = sim::RunEpisode(spec, options);
  EpisodeOutcome e = EvaluationOf(result);
  if (result.ok()) e.violation = sim::TotalViolation(sim::MeasureConstraints(spec, result));
  return e;
}

std::vector<sim::ConstraintValue> MeasureCandidateConstraints(const sim::EpisodeSpec& spec) {
  if (spec.constraints.empty()) return {};
  sim::EpisodeOptions options;
  options.record_trajectory = true;
  options.sample_interval_s = sim::kConstraintSampleS;
  const sim::EpisodeResult result = sim::RunEpisode(spec, options);
  if (!result.ok()) return {};
  return sim::MeasureConstraints(spec, result);
}

EpisodeOutcome EvaluationOf(const sim::EpisodeResult& r) {
  EpisodeOutcome e;
  e.cost = r.cost();
  e.status = r.status;
  e.ise = r.ise;
  e.iae = r.iae;
  e.itae = r.itae;
  e.effort = r.effort;
  e.rhs_evaluations = r.rhs_evaluations;
  return e;
}

}  // namespace dptune
