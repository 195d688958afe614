#include "config/objective.hpp"

#include <cctype>

namespace dptune {

std::string Label(Objective objective) {
  std::string name(ToString(objective));
  for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return name;
}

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

sim::CostIntegral IntegralOf(Objective objective) {
  switch (objective) {
    case Objective::kIse: return sim::CostIntegral::kSquaredError;
    case Objective::kIae: return sim::CostIntegral::kAbsoluteError;
    case Objective::kItae: return sim::CostIntegral::kTimeAbsoluteError;
    case Objective::kEffort: return sim::CostIntegral::kControlEffort;
  }
  return sim::CostIntegral::kSquaredError;
}

}  // namespace dptune
