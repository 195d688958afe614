#include "worker/candidate.hpp"

#include "worker/sim/gains.hpp"

namespace dptune {

CandidateEvaluation EvaluateCandidate(const sim::EpisodeSpec& base,
                                      std::span<const std::string> names,
                                      std::span<const double> values, const CostBound& bound) {
  sim::EpisodeSpec spec = base;
  sim::SetGains(spec.controller.gains, names, values);
  sim::EpisodeOptions options;
  options.cost_bound = bound.value;
  options.bound_on = bound.on;
  return EvaluationOf(sim::RunEpisode(spec, options));
}

CandidateEvaluation EvaluationOf(const sim::EpisodeResult& r) {
  CandidateEvaluation e;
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
