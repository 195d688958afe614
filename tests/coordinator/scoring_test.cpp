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
// the aggregate at or above the candidate's bound whatever the other scenarios give (>= 0), and
// the bound is the least such value, in floating point, for each aggregation.
TEST(ScoringTest, AScenarioBoundIsTheLeastValueThatMakesTheAggregateReachTheBound) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> magnitude(-3.0, 8.0);
  for (Aggregation aggregation : {Aggregation::kMean, Aggregation::kMax, Aggregation::kWeightedSum}) {
    for (size_t n : {1u, 2u, 3u, 7u}) {
      std::vector<double> weights(n);
      for (double& w : weights) w = std::pow(10.0, magnitude(rng) / 4);
      for (int trial = 0; trial < 200; ++trial) {
        const double bound = std::pow(10.0, magnitude(rng));
        const size_t k = static_cast<size_t>(trial) % n;
        const double x = ScenarioBound(aggregation, k, weights, bound);
        ASSERT_TRUE(std::isfinite(x)) << ToString(aggregation) << " n=" << n;
        std::vector<double> values(n, 0.0);
        values[k] = x;
        const double at = n == 1 ? x : Aggregate(aggregation, values, weights);
        EXPECT_GE(at, bound) << ToString(aggregation) << " n=" << n << " bound=" << bound;
        values[k] = std::nextafter(x, 0.0);
        const double below = n == 1 ? values[k] : Aggregate(aggregation, values, weights);
        EXPECT_LT(below, bound) << "not the least: " << ToString(aggregation) << " n=" << n;
        // Whatever the others give, the aggregate stays at or above the bound.
        for (size_t j = 0; j < n; ++j) values[j] = j == k ? x : std::abs(magnitude(rng));
        if (n > 1) {
          EXPECT_GE(Aggregate(aggregation, values, weights), bound);
        }
      }
    }
  }
  const std::vector<double> weights = {1.0, 0.0};
  EXPECT_EQ(ScenarioBound(Aggregation::kWeightedSum, 1, weights, 5.0), kInf) << "weight 0";
  EXPECT_EQ(ScenarioBound(Aggregation::kMean, 0, weights, kInf), kInf) << "no bound";
  EXPECT_EQ(ScenarioBound(Aggregation::kMax, 0, weights, 0.0), 0.0);
}

}  // namespace
}  // namespace dptune
