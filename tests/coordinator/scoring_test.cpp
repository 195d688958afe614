// Numbers in the results files (coordinator/scoring.hpp): ExactNumber reads back as the very same
// double (resume refills the cache from evaluations.csv; the bit-for-bit comparisons of runs read
// these files), and is the shortest text that does.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <algorithm>

#include <gtest/gtest.h>

#include "coordinator/scoring.hpp"

namespace dptune {
namespace {

TEST(ScoringTest, ExactNumberReadsBackBitForBit) {
  std::mt19937_64 rng(7);
  int checked = 0;
  for (int i = 0; i < 200000; ++i) {
    const uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    const std::string text = ExactNumber(v);
    const double back = std::strtod(text.c_str(), nullptr);
    ASSERT_EQ(std::memcmp(&back, &v, sizeof v), 0) << text;
    ++checked;
  }
  EXPECT_GT(checked, 190000);
  for (double v : {0.0, -0.0, 1e-300, 5e-324, 1.7976931348623157e308, 1003.284947, 0.1}) {
    const double back = std::strtod(ExactNumber(v).c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << ExactNumber(v);
  }
}

TEST(ScoringTest, ExactNumberIsTheShortestAndNamesTheSpecialValues) {
  EXPECT_EQ(ExactNumber(0.1), "0.1");
  EXPECT_EQ(ExactNumber(10.0), "10");
  EXPECT_EQ(ExactNumber(-0.0), "-0");
  EXPECT_EQ(ExactNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(ExactNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(ExactNumber(std::nan("")), "nan");
  std::string appended = "x=";
  AppendExactNumber(appended, 2.5);
  EXPECT_EQ(appended, "x=2.5");
}

// Exact pruning over several scenarios (issue 14): a scenario stopped at its ScenarioBound leaves
// the aggregate at or above the candidate's bound whatever the later scenarios give (>= 0), given
// the values of the scenarios before it, and the bound is the least such value, in floating
// point, for each aggregation.
TEST(ScoringTest, AScenarioBoundIsTheLeastValueThatMakesTheAggregateReachTheBound) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> magnitude(-3.0, 8.0);
  auto value = [&] { return std::pow(10.0, magnitude(rng)); };
  for (Aggregation aggregation : {Aggregation::kMean, Aggregation::kMax, Aggregation::kWeightedSum}) {
    for (size_t n : {1u, 2u, 3u, 7u}) {
      std::vector<double> weights(n);
      for (double& w : weights) w = std::pow(10.0, magnitude(rng) / 4);
      for (int trial = 0; trial < 300; ++trial) {
        const double bound = value();
        const size_t k = static_cast<size_t>(trial) % n;
        // The cases before k: nothing yet (0) in a third of the trials, else values that stay
        // below the bound together.
        std::vector<double> before(k);
        for (double& b : before) b = trial % 3 == 0 ? 0.0 : bound * 1e-3 * magnitude(rng) / 8;
        for (double& b : before) b = std::max(b, 0.0);
        const double x = ScenarioBound(aggregation, before, weights, bound);
        ASSERT_TRUE(std::isfinite(x)) << ToString(aggregation) << " n=" << n;
        std::vector<double> values(n, 0.0);
        std::copy(before.begin(), before.end(), values.begin());
        auto aggregate = [&] { return n == 1 ? values[0] : Aggregate(aggregation, values, weights); };
        values[k] = x;
        EXPECT_GE(aggregate(), bound) << ToString(aggregation) << " n=" << n << " bound=" << bound;
        if (x > 0.0) {
          values[k] = std::nextafter(x, 0.0);
          EXPECT_LT(aggregate(), bound) << "not the least: " << ToString(aggregation) << " n=" << n;
        }
        // Whatever the later cases give, the aggregate stays at or above the bound.
        values[k] = x;
        for (size_t j = k + 1; j < n; ++j) values[j] = value();
        EXPECT_GE(aggregate(), bound);
      }
    }
  }
  const std::vector<double> weights = {1.0, 0.0};
  EXPECT_EQ(ScenarioBound(Aggregation::kWeightedSum, std::vector<double>{0.0}, weights, 5.0), kInf)
      << "weight 0";
  EXPECT_EQ(ScenarioBound(Aggregation::kMean, {}, weights, kInf), kInf) << "no bound";
  EXPECT_EQ(ScenarioBound(Aggregation::kMax, {}, weights, 0.0), 0.0);
  // The cases before already reach it (or one failed): 0, the episode may stop at once.
  EXPECT_EQ(ScenarioBound(Aggregation::kMean, std::vector<double>{12.0}, weights, 5.0), 0.0);
  EXPECT_EQ(ScenarioBound(Aggregation::kMean, std::vector<double>{kInf}, weights, 5.0), 0.0);
  // The mean of two: twice the bound less what the first case gave.
  EXPECT_DOUBLE_EQ(ScenarioBound(Aggregation::kMean, std::vector<double>{4.0}, weights, 5.0), 6.0);
}

// Deb's feasibility rules (issue 16) as the one number the swarm compares with <: every pair of
// the table below is ordered as the rules say, and the encoding reads back.
TEST(ScoringTest, TheSwarmCostRanksCandidatesByDebsRules) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const auto candidate = [](double cost, double violation,
                            sim::EpisodeStatus status = sim::EpisodeStatus::kOk) {
    ScoredCandidate c;
    c.objectives = {cost};
    c.violation = violation;
    c.status = status;
    return c;
  };
  // From best to worst: feasible by cost, then infeasible by violation (whatever their cost),
  // then those that cannot be ranked (pruned: a lower bound only; failed).
  const std::vector<ScoredCandidate> ranked = {
      candidate(0.0, 0.0),     candidate(1003.28, 0.0), candidate(1e12, 0.0),
      candidate(0.5, 1e-9),    candidate(1e12, 1e-9),   candidate(0.5, 0.25),
      candidate(0.1, 3.0),     candidate(0.1, 1e30),
  };
  for (size_t a = 0; a < ranked.size(); ++a) {
    for (size_t b = a + 1; b < ranked.size(); ++b) {
      const bool strictly = !(ranked[a].violation > 0 && ranked[b].violation > 0 &&
                              ranked[a].violation == ranked[b].violation);
      if (strictly) {
        EXPECT_LT(SwarmCost(ranked[a]), SwarmCost(ranked[b])) << a << " vs " << b;
      } else {
        EXPECT_EQ(SwarmCost(ranked[a]), SwarmCost(ranked[b])) << a << " vs " << b;
      }
    }
  }
  // Equal violations tie whatever their costs (Deb: infeasible ones compare by violation only).
  EXPECT_EQ(SwarmCost(candidate(0.5, 1e-9)), SwarmCost(candidate(1e12, 1e-9)));
  EXPECT_EQ(SwarmCost(candidate(1.0, 0.0, sim::EpisodeStatus::kPruned)), kInf);
  EXPECT_EQ(SwarmCost(candidate(kInf, 0.0, sim::EpisodeStatus::kDiverged)), kInf);
  // A feasible cost is the objective bit for bit (an unconstrained run's path is unchanged).
  EXPECT_EQ(SwarmCost(candidate(1003.284947, 0.0)), 1003.284947);
  EXPECT_FALSE(IsInfeasibleCost(1003.284947));
  EXPECT_FALSE(IsInfeasibleCost(kInf));
  EXPECT_TRUE(IsInfeasibleCost(SwarmCost(candidate(1.0, 0.25))));
  // The violation reads back to rounding (relative 1e-15).
  EXPECT_NEAR(ViolationOfCost(SwarmCost(candidate(1.0, 0.25))), 0.25, 1e-15);
  EXPECT_EQ(ViolationOfCost(1003.0), 0.0);
}

}  // namespace
}  // namespace dptune
