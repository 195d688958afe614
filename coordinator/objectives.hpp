#pragma once
/// A candidate's score from its episodes: one objective's value, the aggregate over scenarios, and
/// the bound that prunes a scenario (the objectives themselves: config/objective.hpp).

#include <span>

#include "config/objective.hpp"
#include "worker/candidate.hpp"

namespace dptune {

/// The objective's value of one episode (a lower bound when it was pruned); +infinity when the
/// episode failed (a failed episode is a very bad candidate whatever the objective).
double ObjectiveValue(const EpisodeOutcome& evaluation, Objective objective);

/// The bound on scenario k's objective value (k = before.size()) that makes the aggregate reach
/// `bound` whatever the later scenarios give (they are >= 0), given the values of the scenarios
/// before it: the least x >= 0 with Aggregate(aggregation, (before, x, 0, ..., 0), weights) >=
/// bound; 0 when `before` alone reaches it; +inf when no x does (bound +inf, or a weight of 0).
/// Aggregate is non-decreasing in every value (weights >= 0), so a scenario stopped at this bound
/// leaves the aggregate >= bound as well, in floating point too (docs/pruning.md).
/// Precondition: before.size() < weights.size().
double ScenarioBound(Aggregation aggregation, std::span<const double> before,
                     std::span<const double> weights, double bound);

/// mean, max or sum_i weights[i] * values[i]. Any +inf or NaN value makes the result +inf.
/// Precondition: values non-empty; weights the same size as values (used by kWeightedSum only).
double Aggregate(Aggregation aggregation, std::span<const double> values,
                 std::span<const double> weights);

}  // namespace dptune
