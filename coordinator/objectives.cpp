#include "coordinator/objectives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/check.hpp"

namespace dptune {

std::string_view ToString(Objective objective) {
  switch (objective) {
    case Objective::kIse:
      return "ise";
    case Objective::kIae:
      return "iae";
    case Objective::kItae:
      return "itae";
    case Objective::kEffort:
      return "effort";
  }
  return "?";
}

std::string_view ToString(Aggregation aggregation) {
  switch (aggregation) {
    case Aggregation::kMean:
      return "mean";
    case Aggregation::kMax:
      return "max";
    case Aggregation::kWeightedSum:
      return "weighted_sum";
  }
  return "?";
}

double ObjectiveValue(const CandidateEvaluation& e, Objective objective) {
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

sim::CostIntegral IntegralOf(Objective objective) {
  switch (objective) {
    case Objective::kIse: return sim::CostIntegral::kSquaredError;
    case Objective::kIae: return sim::CostIntegral::kAbsoluteError;
    case Objective::kItae: return sim::CostIntegral::kTimeAbsoluteError;
    case Objective::kEffort: return sim::CostIntegral::kControlEffort;
  }
  return sim::CostIntegral::kSquaredError;
}

double ScenarioBound(Aggregation aggregation, size_t k, std::span<const double> weights,
                     double bound) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  DPTUNE_CHECK(k < weights.size());
  if (!(bound < kInf)) return kInf;
  if (bound <= 0.0) return 0.0;
  const size_t n = weights.size();
  if (n == 1) return bound;  // one scenario: its value is the score (ScoreOverScenarios)
  std::vector<double> values(n, 0.0);
  auto reaches = [&](double x) {
    values[k] = x;
    return Aggregate(aggregation, values, weights) >= bound;
  };
  // An estimate, then the exact least value by stepping in ulps (a few steps: the estimate is
  // within rounding of the answer, and Aggregate is monotone in x).
  double x = bound;
  if (aggregation == Aggregation::kMean) x = bound * static_cast<double>(n);
  if (aggregation == Aggregation::kWeightedSum) {
    if (!(weights[k] > 0.0)) return kInf;
    x = bound / weights[k];
  }
  if (!std::isfinite(x)) return kInf;
  int guard = 0;
  while (!reaches(x)) {
    x = std::nextafter(x, kInf);
    if (!std::isfinite(x) || ++guard > 64) return kInf;
  }
  while (x > 0.0 && reaches(std::nextafter(x, 0.0)) && ++guard <= 128) x = std::nextafter(x, 0.0);
  return x;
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
