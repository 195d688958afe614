#include "coordinator/objectives.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <limits>
#include <vector>

#include "common/check.hpp"

namespace dptune {

double ObjectiveValue(const EpisodeOutcome& e, Objective objective) {
  if (e.status != sim::EpisodeStatus::kOk && e.status != sim::EpisodeStatus::kPruned) {
    return std::numeric_limits<double>::infinity();
  }
  switch (objective) {
    case Objective::kIse:
      return e.ise;
    case Objective::kIae:
      return e.iae;
    case Objective::kItae:
      return e.itae;
    case Objective::kEffort:
      return e.effort;
  }
  return std::numeric_limits<double>::infinity();
}

double ScenarioBound(Aggregation aggregation, std::span<const double> before,
                     std::span<const double> weights, double bound) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const size_t n = weights.size();
  const size_t k = before.size();
  DPTUNE_CHECK(k < n);
  if (!(bound < kInf)) return kInf;
  if (n == 1) return std::max(bound, 0.0);  // one scenario: its value is the score
  std::vector<double> values(n, 0.0);
  std::copy(before.begin(), before.end(), values.begin());
  auto reaches = [&](double x) {
    values[k] = x;
    return Aggregate(aggregation, values, weights) >= bound;
  };
  if (reaches(0.0)) return 0.0;
  // A value that reaches the bound (Aggregate is non-decreasing in x), then the least one by
  // bisection over the bit patterns of the non-negative doubles, which are ordered as the values.
  double high = std::max(bound, 1e-300);
  for (int doublings = 0; !reaches(high); ++doublings) {
    high *= 2.0;
    if (!std::isfinite(high) || doublings > 2100) return kInf;  // e.g. a weight of 0
  }
  uint64_t lo = 0, hi = std::bit_cast<uint64_t>(high);  // reaches(lo) false, reaches(hi) true
  while (hi - lo > 1) {
    const uint64_t mid = lo + (hi - lo) / 2;
    if (reaches(std::bit_cast<double>(mid))) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return std::bit_cast<double>(hi);
}

double Aggregate(Aggregation aggregation, std::span<const double> values,
                 std::span<const double> weights) {
  DPTUNE_CHECK(!values.empty() && weights.size() == values.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (double v : values) {
    if (!std::isfinite(v)) return kInf;
  }
  switch (aggregation) {
    case Aggregation::kMean: {
      double sum = 0.0;
      for (double v : values) sum += v;
      return sum / static_cast<double>(values.size());
    }
    case Aggregation::kMax:
      return *std::max_element(values.begin(), values.end());
    case Aggregation::kWeightedSum: {
      double sum = 0.0;
      for (size_t i = 0; i < values.size(); ++i) sum += weights[i] * values[i];
      return sum;
    }
  }
  return kInf;
}

}  // namespace dptune
