#pragma once
/// In-process evaluator: the jobs of a batch on the process's episode pool (worker/episode_pool.hpp,
/// the same pool type a DDS worker runs its episodes on).

#include <memory>
#include <string>
#include <vector>

#include "coordinator/evaluator.hpp"
#include "worker/episode_pool.hpp"
#include "worker/sim/episode.hpp"

namespace dptune {

class LocalEvaluator final : public Evaluator {
 public:
  /// threads >= 1. `scenarios` are the run's episodes (a job names one by index); `names` are the
  /// search-space gain names the candidates' values belong to.
  LocalEvaluator(std::vector<sim::EpisodeSpec> scenarios, std::vector<std::string> names,
                 int threads);
  /// One scenario.
  LocalEvaluator(sim::EpisodeSpec spec, std::vector<std::string> names, int threads)
      : LocalEvaluator(std::vector<sim::EpisodeSpec>{std::move(spec)}, std::move(names), threads) {}

  Expected<std::vector<EpisodeOutcome>> Evaluate(
      std::span<const EvaluationJob> jobs) override;
  std::string Describe() const override;

 private:
  const std::vector<sim::EpisodeSpec> scenarios_;
  const std::vector<std::string> names_;
  EpisodePool pool_;
};

}  // namespace dptune
