#include "coordinator/local_evaluator.hpp"

#include <algorithm>
#include <vector>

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
  // Each pool item evaluates a group of jobs, in SIMD lanes where it can (EvaluateCandidates);
  // the results are the bits of one job at a time.
  const size_t group = CandidateGroupSize(jobs.size(), static_cast<size_t>(pool_.threads()));
  const size_t groups = (jobs.size() + group - 1) / group;
  pool_.ParallelFor(groups, [&](size_t g) {
    const size_t begin = g * group, end = std::min(jobs.size(), begin + group);
    std::vector<CandidateJob> batch;
    batch.reserve(end - begin);
    for (size_t i = begin; i < end; ++i) {
      batch.push_back({&scenarios_[static_cast<size_t>(jobs[i].scenario)], jobs[i].values,
                       {jobs[i].cost_bound, jobs[i].bound_on}});
    }
    std::vector<EpisodeOutcome> outcomes = EvaluateCandidates(names_, batch);
    for (size_t i = begin; i < end; ++i) {
      results[i] = std::move(outcomes[i - begin]);
      results[i].worker = "local";
    }
  });
  return results;
}

std::string LocalEvaluator::Describe() const {
  return "in-process, " + std::to_string(pool_.threads()) + " thread" +
         (pool_.threads() == 1 ? "" : "s");
}

}  // namespace dptune
