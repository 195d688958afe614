#pragma once
/// What a candidate is scored by, and how several scenarios' scores become one.

#include <span>
#include <string_view>

#include "worker/candidate.hpp"

namespace dptune {

enum class Objective { kIse, kIae, kItae, kEffort };
enum class Aggregation { kMean, kMax, kWeightedSum };

/// "ise", "iae", "itae", "effort".
std::string_view ToString(Objective objective);
std::string_view ToString(Aggregation aggregation);

/// The objective's value of one episode (a lower bound when it was pruned); +infinity when the
/// episode failed (a failed episode is a very bad candidate whatever the objective).
double ObjectiveValue(const CandidateEvaluation& evaluation, Objective objective);

/// The episode integral an objective is.
sim::CostIntegral IntegralOf(Objective objective);

/// The bound on one scenario's objective value that makes the aggregate reach `bound` whatever
/// the other scenarios give (they are >= 0): the least x >= 0 with
/// Aggregate(aggregation, e_k x, weights) >= bound, e_k x the vector that is x at k and 0
/// elsewhere; +inf when no x does (bound +inf, or a weight of 0). Aggregate is non-decreasing in
/// every value (non-negative weights), so a scenario stopped at this bound leaves the aggregate
/// >= bound as well, in floating point too (docs/pruning.md). `scenarios` = weights.size() >= 1.
double ScenarioBound(Aggregation aggregation, size_t k, std::span<const double> weights,
                     double bound);

/// mean, max or sum_i weights[i] * values[i]. Any +inf or NaN value makes the result +inf.
/// Precondition: values non-empty; weights the same size as values (used by kWeightedSum only).
double Aggregate(Aggregation aggregation, std::span<const double> values,
                 std::span<const double> weights);

}  // namespace dptune
