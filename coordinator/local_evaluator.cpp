#include "coordinator/local_evaluator.hpp"

#include "common/check.hpp"

namespace dptune {

LocalEvaluator::LocalEvaluator(std::vector<sim::EpisodeSpec> scenarios,
                               std::vector<std::string> names, int threads)
    : scenarios_(std::move(scenarios)), names_(std::move(names)), pool_(threads) {
  DPTUNE_CHECK(!scenarios_.empty());
}

Expected<std::vector<EpisodeOutcome>> LocalEvaluator::Evaluate(
    std::span<const EvaluationJob> jobs) {
  std::vector<EpisodeOutcome> results(jobs.size());
  for (const EvaluationJob& j : jobs) {
    DPTUNE_CHECK(j.values.size() == names_.size());
    DPTUNE_CHECK(j.scenario >= 0 && static_cast<size_t>(j.scenario) < scenarios_.size());
  }
  pool_.ParallelFor(jobs.size(), [&](size_t i) {
    results[i] = EvaluateCandidate(scenarios_[jobs[i].scenario], names_, jobs[i].values,
                                   {jobs[i].cost_bound, jobs[i].bound_on});
    results[i].worker = "local";
  });
  return results;
}

std::string LocalEvaluator::Describe() const {
  return "in-process, " + std::to_string(pool_.threads()) + " thread" +
         (pool_.threads() == 1 ? "" : "s");
}

}  // namespace dptune
