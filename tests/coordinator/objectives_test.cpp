// What a candidate is scored by (coordinator/objectives.hpp): each objective reads its own
// integral, a failed episode is +inf whatever the objective, and the aggregation rules.
#include "coordinator/objectives.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace dptune {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

EpisodeOutcome Episode(sim::EpisodeStatus status) {
  EpisodeOutcome e;
  e.status = status;
  e.ise = 1.0;
  e.iae = 2.0;
  e.itae = 3.0;
  e.effort = 4.0;
  return e;
}

TEST(ObjectivesTest, EachObjectiveIsItsIntegralAndNamesIt) {
  const struct {
    Objective objective;
    const char* name;
    sim::CostIntegral integral;
    double value;
  } rows[] = {
      {Objective::kIse, "ise", sim::CostIntegral::kSquaredError, 1.0},
      {Objective::kIae, "iae", sim::CostIntegral::kAbsoluteError, 2.0},
      {Objective::kItae, "itae", sim::CostIntegral::kTimeAbsoluteError, 3.0},
      {Objective::kEffort, "effort", sim::CostIntegral::kControlEffort, 4.0},
  };
  for (const auto& r : rows) {
    EXPECT_EQ(ToString(r.objective), r.name);
    EXPECT_EQ(IntegralOf(r.objective), r.integral) << r.name;
    EXPECT_EQ(ObjectiveValue(Episode(sim::EpisodeStatus::kOk), r.objective), r.value) << r.name;
    // A pruned episode's value is the lower bound it reached: it counts as it is.
    EXPECT_EQ(ObjectiveValue(Episode(sim::EpisodeStatus::kPruned), r.objective), r.value);
    EXPECT_EQ(IntegralValue(Episode(sim::EpisodeStatus::kOk), r.integral), r.value) << r.name;
  }
}

TEST(ObjectivesTest, AFailedEpisodeIsInfiniteWhateverTheObjective) {
  for (sim::EpisodeStatus status :
       {sim::EpisodeStatus::kDiverged, sim::EpisodeStatus::kNonFinite,
        sim::EpisodeStatus::kStepSizeUnderflow, sim::EpisodeStatus::kTooManySteps}) {
    for (Objective o : {Objective::kIse, Objective::kIae, Objective::kItae, Objective::kEffort}) {
      EXPECT_EQ(ObjectiveValue(Episode(status), o), kInf) << sim::ToString(status);
    }
  }
}

TEST(ObjectivesTest, AggregationsAndTheirNames) {
  const std::vector<double> values{1.0, 4.0, 2.5};
  const std::vector<double> weights{0.5, 0.25, 2.0};
  EXPECT_EQ(ToString(Aggregation::kMean), "mean");
  EXPECT_EQ(ToString(Aggregation::kMax), "max");
  EXPECT_EQ(ToString(Aggregation::kWeightedSum), "weighted_sum");
  // Exact in binary floating point: these sums and quotients round to the same double.
  EXPECT_EQ(Aggregate(Aggregation::kMean, values, weights), 2.5);
  EXPECT_EQ(Aggregate(Aggregation::kMax, values, weights), 4.0);
  EXPECT_EQ(Aggregate(Aggregation::kWeightedSum, values, weights), 0.5 + 1.0 + 5.0);
  // One failed case (+inf) or a NaN makes the aggregate +inf under every rule.
  for (Aggregation a : {Aggregation::kMean, Aggregation::kMax, Aggregation::kWeightedSum}) {
    EXPECT_EQ(Aggregate(a, std::vector<double>{1.0, kInf, 2.0}, weights), kInf) << ToString(a);
    EXPECT_EQ(Aggregate(a, std::vector<double>{1.0, std::nan(""), 2.0}, weights), kInf);
  }
}

}  // namespace
}  // namespace dptune
