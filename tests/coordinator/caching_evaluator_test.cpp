#include <limits>

#include <gtest/gtest.h>

#include "coordinator/caching_evaluator.hpp"

namespace dptune {
namespace {

// Counts what reaches the real evaluator; cost = sum of values + 100 * scenario. A job whose
// cost_bound is below that comes back pruned at its bound (as an episode stops at the first step
// that reaches it), its ISE the value it stopped at.
class CountingEvaluator final : public Evaluator {
 public:
  Expected<std::vector<EpisodeOutcome>> Evaluate(
      std::span<const EvaluationJob> jobs) override {
    std::vector<EpisodeOutcome> out;
    for (const EvaluationJob& j : jobs) {
      ++calls;
      bounds.push_back(j.cost_bound);
      EpisodeOutcome e;
      e.cost = 100.0 * j.scenario;
      for (double v : j.values) e.cost += v;
      if (e.cost > j.cost_bound) {
        e.cost = j.cost_bound;
        e.status = sim::EpisodeStatus::kPruned;
      }
      e.ise = e.cost;
      out.push_back(e);
    }
    return out;
  }
  std::string Describe() const override { return "counting"; }
  int calls = 0;
  std::vector<double> bounds;  // of every job simulated
};

TEST(CachingEvaluatorTest, IdenticalCandidatesAreEvaluatedOnce) {
  CountingEvaluator inner;
  CachingEvaluator cache(inner);
  const std::vector<EvaluationJob> batch1 = {{{1, 2}, 0}, {{3, 4}, 0}, {{1, 2}, 0}};
  auto r1 = cache.Evaluate(batch1);
  ASSERT_TRUE(r1.ok());
  EXPECT_EQ(inner.calls, 2);
  EXPECT_EQ((*r1)[0].cost, 3.0);
  EXPECT_EQ((*r1)[2].cost, 3.0);
  EXPECT_FALSE((*r1)[0].cached);
  EXPECT_TRUE((*r1)[2].cached);
  const std::vector<EvaluationJob> batch2 = {{{3, 4}, 0}, {{5, 6}, 0}};
  auto r2 = cache.Evaluate(batch2);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(inner.calls, 3);
  EXPECT_TRUE((*r2)[0].cached);
  EXPECT_EQ((*r2)[0].cost, 7.0);
  EXPECT_EQ(cache.hits(), 2);
  EXPECT_EQ(cache.misses(), 3);
}

// Bit-for-bit keys: 0.1 + 0.2 and 0.3 differ in the last bit and are different candidates;
// -0.0 and 0.0 too; and the same gains in two scenarios are two episodes.
TEST(CachingEvaluatorTest, KeysAreScenarioAndBitPatterns) {
  CountingEvaluator inner;
  CachingEvaluator cache(inner);
  const std::vector<EvaluationJob> batch = {
      {{0.1 + 0.2}, 0}, {{0.3}, 0}, {{0.0}, 0}, {{-0.0}, 0}, {{0.3}, 1}};
  auto r = cache.Evaluate(batch);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(inner.calls, 5);
  EXPECT_EQ((*r)[4].cost, 100.3);
}

// Exact pruning (issue 14): a pruned entry says "cost >= x". It answers a job whose bound is at
// most x (that job would have been pruned too, or its cost is >= x anyway), and a job with a
// higher bound is simulated again and replaces it; a complete entry answers any bound.
TEST(CachingEvaluatorTest, APrunedEntryAnswersOnlyBoundsItReached) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  CountingEvaluator inner;
  CachingEvaluator cache(inner);
  auto job = [](double v, double bound) {
    EvaluationJob j{{v}, 0};
    j.cost_bound = bound;
    return j;
  };
  auto r = cache.Evaluate(std::vector<EvaluationJob>{job(10, 4)});  // pruned at 4
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)[0].status, sim::EpisodeStatus::kPruned);
  EXPECT_EQ((*r)[0].cost, 4.0);
  struct Case {
    double bound;
    bool simulated;
    sim::EpisodeStatus status;
    double cost;
  };
  // In this order: each row sees the cache the rows above left.
  const Case table[] = {
      {3.0, false, sim::EpisodeStatus::kPruned, 4.0},  // 4 >= 3: the entry answers
      {4.0, false, sim::EpisodeStatus::kPruned, 4.0},  // reached exactly
      {6.0, true, sim::EpisodeStatus::kPruned, 6.0},   // above what it knows: simulated again
      {kInf, true, sim::EpisodeStatus::kOk, 10.0},     // the full episode replaces it
      {1.0, false, sim::EpisodeStatus::kOk, 10.0},     // a complete entry answers any bound
  };
  for (const Case& c : table) {
    const int before = inner.calls;
    auto a = cache.Evaluate(std::vector<EvaluationJob>{job(10, c.bound)});
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(inner.calls - before, c.simulated ? 1 : 0) << "bound " << c.bound;
    EXPECT_EQ((*a)[0].status, c.status) << "bound " << c.bound;
    EXPECT_EQ((*a)[0].cost, c.cost) << "bound " << c.bound;
    EXPECT_EQ((*a)[0].cached, !c.simulated) << "bound " << c.bound;
  }
  // MarkPruned keeps a complete entry as "cost >= its value" (what a resume refills).
  cache.MarkPruned(job(10, kInf));
  auto marked = cache.Evaluate(std::vector<EvaluationJob>{job(10, 5)});
  EXPECT_EQ((*marked)[0].status, sim::EpisodeStatus::kPruned);
  EXPECT_EQ((*marked)[0].cost, 10.0);
  const int before = inner.calls;
  (void)cache.Evaluate(std::vector<EvaluationJob>{job(10, kInf)});
  EXPECT_EQ(inner.calls - before, 1) << "a marked entry answers no bound above its value";
}

// Copies of one candidate in a batch are simulated once, with the highest of their bounds, so
// that the answer is valid for each of them.
TEST(CachingEvaluatorTest, CopiesInABatchRunWithTheirHighestBound) {
  CountingEvaluator inner;
  CachingEvaluator cache(inner);
  std::vector<EvaluationJob> batch = {{{10}, 0}, {{10}, 0}, {{10}, 0}};
  batch[0].cost_bound = 2;
  batch[1].cost_bound = 7;
  batch[2].cost_bound = 5;
  auto r = cache.Evaluate(batch);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(inner.bounds, std::vector<double>{7.0});
  for (const EpisodeOutcome& e : *r) {
    EXPECT_EQ(e.status, sim::EpisodeStatus::kPruned);
    EXPECT_EQ(e.cost, 7.0);
  }
}

}  // namespace
}  // namespace dptune
