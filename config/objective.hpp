#pragma once
/// What a run scores a candidate by (the config's cost.objectives) and how several scenarios'
/// scores become one (cost.aggregation): the names, as the config spells them and outputs show
/// them. The arithmetic on scores is the coordinator's (coordinator/objectives.hpp).

#include <string>
#include <string_view>

#include "worker/sim/episode.hpp"

namespace dptune {

enum class Objective { kIse, kIae, kItae, kEffort };
enum class Aggregation { kMean, kMax, kWeightedSum };

/// "ise", "iae", "itae", "effort".
std::string_view ToString(Objective objective);
std::string_view ToString(Aggregation aggregation);
/// "ISE", "EFFORT": an objective as outputs name it (best.json "objective", the progress line).
std::string Label(Objective objective);

/// The episode integral an objective is.
sim::CostIntegral IntegralOf(Objective objective);

}  // namespace dptune
