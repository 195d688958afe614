#include "coordinator/caching_evaluator.hpp"

#include <algorithm>
#include <bit>

namespace dptune {

bool CachingEvaluator::Answers(const EpisodeOutcome& cached, const EvaluationJob& job) {
  // A pruned entry holds the objective's value where it stopped: a lower bound of the full one.
  return cached.status != sim::EpisodeStatus::kPruned ||
         IntegralValue(cached, job.bound_on) >= job.cost_bound;
}

CachingEvaluator::Key CachingEvaluator::KeyOf(const EvaluationJob& job) {
  Key key(job.values.size() + 1);
  key[0] = static_cast<uint64_t>(job.scenario);
  for (size_t i = 0; i < job.values.size(); ++i) key[i + 1] = std::bit_cast<uint64_t>(job.values[i]);
  return key;
}

void CachingEvaluator::Insert(const EvaluationJob& job, const EpisodeOutcome& evaluation) {
  cache_[KeyOf(job)] = evaluation;
}

void CachingEvaluator::MarkPruned(const EvaluationJob& job) {
  auto it = cache_.find(KeyOf(job));
  if (it != cache_.end() && it->second.status == sim::EpisodeStatus::kOk) {
    it->second.status = sim::EpisodeStatus::kPruned;
  }
}

Expected<std::vector<EpisodeOutcome>> CachingEvaluator::Evaluate(
    std::span<const EvaluationJob> jobs) {
  std::vector<EpisodeOutcome> results(jobs.size());
  std::vector<EvaluationJob> to_run;
  std::vector<Key> to_run_keys;
  std::map<Key, size_t> first_in_batch;  // key -> index into to_run
  std::vector<int64_t> source(jobs.size(), -1);
  for (size_t i = 0; i < jobs.size(); ++i) {
    Key key = KeyOf(jobs[i]);
    if (auto it = cache_.find(key); it != cache_.end() && Answers(it->second, jobs[i])) {
      results[i] = it->second;
      results[i].cached = true;
      ++hits_;
      continue;
    }
    auto [it, inserted] = first_in_batch.try_emplace(key, to_run.size());
    if (inserted) {
      to_run.push_back(jobs[i]);
      to_run_keys.push_back(std::move(key));
      ++misses_;
    } else {
      // Simulated once, with the highest bound of its copies: its answer serves each of them.
      EvaluationJob& first = to_run[it->second];
      first.cost_bound = std::max(first.cost_bound, jobs[i].cost_bound);
      ++hits_;
    }
    source[i] = static_cast<int64_t>(it->second);
  }
  auto fresh = inner_.Evaluate(to_run);
  if (!fresh.ok()) return fresh.status();
  for (size_t j = 0; j < to_run.size(); ++j) cache_[to_run_keys[j]] = (*fresh)[j];
  std::vector<bool> used(to_run.size(), false);
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (source[i] < 0) continue;
    const auto j = static_cast<size_t>(source[i]);
    results[i] = (*fresh)[j];
    results[i].cached = used[j];  // the second and later copies in a batch were not simulated
    used[j] = true;
  }
  return results;
}

}  // namespace dptune
