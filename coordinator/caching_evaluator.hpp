#pragma once
/// An evaluation cache in front of any Evaluator: a candidate identical bit for bit to one already
/// evaluated in this run is answered from memory (episodes are pure functions of spec and gains),
/// and duplicates within one batch are evaluated once. A pruned evaluation is kept as "cost >=
/// its lower bound": it answers a later job whose cost_bound is at most that, and a job with a
/// higher bound is simulated again (and replaces it).

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "coordinator/evaluator.hpp"

namespace dptune {

class CachingEvaluator final : public Evaluator {
 public:
  explicit CachingEvaluator(Evaluator& inner) : inner_(inner) {}

  Expected<std::vector<EpisodeOutcome>> Evaluate(
      std::span<const EvaluationJob> jobs) override;
  std::string Describe() const override { return inner_.Describe() + ", cache"; }

  int64_t hits() const { return hits_; }
  int64_t misses() const { return misses_; }
  /// Seeds the cache (e.g. on resume, from evaluations.csv).
  void Insert(const EvaluationJob& job, const EpisodeOutcome& evaluation);
  /// Keeps a complete entry of job as pruned at its value (still true: the full value is >= it),
  /// as a resume would refill it from a row that says "pruned". Failures and absent entries stay.
  void MarkPruned(const EvaluationJob& job);

 private:
  using Key = std::vector<uint64_t>;  // the scenario, then the doubles' bit patterns
  static Key KeyOf(const EvaluationJob& job);
  /// Whether `cached` is a valid answer to `job`.
  static bool Answers(const EpisodeOutcome& cached, const EvaluationJob& job);

  Evaluator& inner_;
  std::map<Key, EpisodeOutcome> cache_;
  int64_t hits_ = 0;
  int64_t misses_ = 0;
};

}  // namespace dptune
