#include "worker/candidate.hpp"

#include <algorithm>

#include "worker/sim/episode_batch.hpp"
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

std::vector<EpisodeOutcome> EvaluateCandidates(std::span<const std::string> names,
                                               std::span<const CandidateJob> jobs) {
  std::vector<EpisodeOutcome> out(jobs.size());
  // The specs with their gains set, for the jobs without constraints (those record a
  // trajectory: one by one).
  std::vector<sim::EpisodeSpec> specs;
  std::vector<size_t> where;
  specs.reserve(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    const CandidateJob& job = jobs[i];
    if (!job.base->constraints.empty()) {
      out[i] = EvaluateCandidate(*job.base, names, job.values, job.bound);
      continue;
    }
    specs.push_back(*job.base);
    sim::SetGains(specs.back().controller.gains, names, job.values);
    where.push_back(i);
  }
  std::vector<sim::EpisodeJob> episodes(specs.size());
  for (size_t k = 0; k < specs.size(); ++k) {
    episodes[k].spec = &specs[k];
    episodes[k].options.cost_bound = jobs[where[k]].bound.value;
    episodes[k].options.bound_on = jobs[where[k]].bound.on;
  }
  const std::vector<sim::EpisodeResult> results = sim::RunEpisodes(episodes);
  for (size_t k = 0; k < results.size(); ++k) out[where[k]] = EvaluationOf(results[k]);
  return out;
}

size_t CandidateGroupSize(size_t jobs, size_t threads) {
  const size_t share = (jobs + std::max<size_t>(threads, 1) - 1) / std::max<size_t>(threads, 1);
  return std::clamp<size_t>(share, 1, 2 * static_cast<size_t>(sim::EpisodeLanes()));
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
