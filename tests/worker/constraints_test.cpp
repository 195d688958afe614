// Constraints on an episode (issue 16): each measure is the episode's own (checked against the
// full-resolution outputs `simulate` reports), the violation follows its formula, and measuring
// does not change the costs; a group of candidates (EvaluateCandidates) is answered as each alone.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "config/config.hpp"
#include "config/config_proto.hpp"
#include "tests/support/config_text.hpp"
#include "worker/candidate.hpp"
#include "worker/episode_summary.hpp"
#include "worker/sim/episode_batch.hpp"
#include "worker/sim/gains.hpp"

namespace dptune {
namespace {

using ::testing::HasSubstr;

// The paper's calm scenario with thruster limits the controller runs into, 600 s.
constexpr char kLimited[] = R"(
scenario { t_final_s: 600 }
thrusters { max_force: [0.5, 0.5, 0.1] }
)";

sim::EpisodeSpec Spec(const std::string& text) { return testing::SpecFromText(text, "c.textproto"); }

TEST(ConstraintsTest, EachMeasureIsWhatTheEpisodesOutputsSay) {
  const sim::EpisodeSpec spec = Spec(std::string(kLimited) + R"(
constraint { kind: THRUSTER_USAGE max: 0.1 }
constraint { kind: SATURATED_TIME axis: PSI max: 10 }
constraint { kind: SETTLING_TIME max: 100 }
constraint { kind: FOOTPRINT max: 0.01 }
)");
  // Every axis has a limit: three usage constraints, one saturated time, three settling times,
  // one footprint.
  ASSERT_EQ(spec.constraints.size(), 8u);
  const std::vector<sim::ConstraintValue> values = MeasureCandidateConstraints(spec);
  ASSERT_EQ(values.size(), 8u);
  // The outputs of `simulate` (0.01 s grid) for the same episode.
  const EpisodeSummary summary = SimulateWithMetrics(spec);
  const sim::Trajectory& fine = summary.result.trajectory;
  for (int axis = 0; axis < 3; ++axis) {
    double peak = 0.0;
    for (const sim::Vec3& tau : fine.tau_commanded) peak = std::max(peak, std::abs(tau[axis]));
    // The usage sampled every 0.1 s can only miss a peak between samples: <= the fine one, and
    // within 1 % of it (the command changes by far less than that in 0.1 s here).
    const double usage = values[static_cast<size_t>(axis)].value;
    EXPECT_LE(usage, peak / spec.thrusters.max_force[axis] * (1 + 1e-12)) << axis;
    EXPECT_GT(usage, 0.99 * peak / spec.thrusters.max_force[axis]) << axis;
    // The settling times: within the coarser grid's 0.1 s of the reported ones.
    EXPECT_NEAR(values[static_cast<size_t>(4 + axis)].value, summary.axes[axis].settling_time_s,
                0.1 + 1e-9)
        << axis;
  }
  // The yaw moment saturates at the start (the 4 rad heading error): the time is the episode's
  // integral, exactly.
  EXPECT_GT(values[3].value, 1.0);
  EXPECT_EQ(values[3].value, summary.result.saturated_time_s.z());
  // The footprint after settling: the 95 % radius of the fine grid's samples, to 5 % (a
  // percentile of a tenth of the samples).
  ASSERT_TRUE(summary.footprint.has_value());
  EXPECT_NEAR(values[7].value, summary.footprint->radius95, 0.05 * summary.footprint->radius95);
  // violation = max(0, value - max) / max.
  for (size_t k = 0; k < values.size(); ++k) {
    const double max = spec.constraints[k].max;
    EXPECT_DOUBLE_EQ(values[k].violation, std::max(0.0, values[k].value - max) / max) << k;
  }
  EXPECT_GT(values[0].violation, 0.0) << "surge: more than a tenth of the limit is asked for";
}

// Settling is MATLAB stepinfo's, as in the results: against the episode's final value, so a short
// episode "settles" near its end (and a constraint on it is violated), and an axis without a step
// has none.
TEST(ConstraintsTest, AShortEpisodeSettlesNearItsEndAndNoStepIsNone) {
  // 20 s: the vessel is still on its way. y starts on its set-point: no step.
  const sim::EpisodeSpec spec = Spec(R"(
scenario { t_final_s: 20 initial_q: [-10, 0, 4] }
constraint { kind: SETTLING_TIME max: 5 }
constraint { kind: FOOTPRINT max: 1 }
)");
  const std::vector<sim::ConstraintValue> values = MeasureCandidateConstraints(spec);
  ASSERT_EQ(values.size(), 4u);
  EXPECT_GT(values[0].value, 15.0);
  EXPECT_LE(values[0].value, 20.0);
  EXPECT_DOUBLE_EQ(values[0].violation, (values[0].value - 5.0) / 5.0);
  EXPECT_EQ(values[1].value, 0.0) << "no step on y";
  EXPECT_EQ(values[1].violation, 0.0);
  EXPECT_GT(values[2].value, 5.0);
  // The footprint after the last axis settled: metres from the set-point still.
  EXPECT_GT(values[3].value, 1.0);
  EXPECT_GT(values[3].violation, 0.0);
}

TEST(ConstraintsTest, MeasuringChangesNoCostAndOnlyACompleteEpisodeHasAViolation) {
  const sim::EpisodeSpec plain = Spec(kLimited);
  const sim::EpisodeSpec constrained =
      Spec(std::string(kLimited) + "constraint { kind: THRUSTER_USAGE axis: X max: 1 }\n");
  const std::vector<std::string> names = {"kq1", "kq2"};
  const std::vector<double> values = {3.0, 4.0};
  const EpisodeOutcome a = EvaluateCandidate(plain, names, values);
  const EpisodeOutcome b = EvaluateCandidate(constrained, names, values);
  EXPECT_EQ(a.ise, b.ise);
  EXPECT_EQ(a.effort, b.effort);
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_EQ(a.violation, 0.0);
  EXPECT_GT(b.violation, 0.0);
  // The same violation as the results measure for these gains.
  sim::EpisodeSpec with_gains = constrained;
  sim::SetGains(with_gains.controller.gains, names, values);
  EXPECT_EQ(b.violation, sim::TotalViolation(MeasureCandidateConstraints(with_gains)));
  // Pruned: the episode stopped early, its measures would be of a part; it is not feasible or
  // infeasible, it cannot win (violation 0, status pruned).
  const EpisodeOutcome pruned =
      EvaluateCandidate(constrained, names, values, {0.5 * b.ise, sim::CostIntegral::kSquaredError});
  EXPECT_EQ(pruned.status, sim::EpisodeStatus::kPruned);
  EXPECT_EQ(pruned.violation, 0.0);
}

// EvaluateCandidates (a thread's group of jobs, in SIMD lanes where they can run there) answers
// each job with the bits EvaluateCandidate gives it alone: constrained and plain jobs mixed, with
// and without bounds, in any order.
TEST(ConstraintsTest, AGroupOfCandidatesIsAnsweredAsEachAlone) {
  const sim::EpisodeSpec plain = Spec(kLimited);
  const sim::EpisodeSpec constrained =
      Spec(std::string(kLimited) + "constraint { kind: THRUSTER_USAGE axis: X max: 1 }\n");
  const std::vector<std::string> names = {"kq1", "kq2"};
  const std::vector<std::vector<double>> values = {{3.0, 4.0}, {0.5, 9.0}, {7.0, 0.2}, {1.0, 1.0},
                                                   {9.9, 9.9}};
  std::vector<CandidateJob> jobs;
  for (size_t i = 0; i < values.size(); ++i) {
    for (const sim::EpisodeSpec* spec : {&plain, &constrained}) {
      jobs.push_back({spec, values[i], {}});
      jobs.push_back({spec, values[i], {500.0 + 100.0 * static_cast<double>(i),
                                        sim::CostIntegral::kSquaredError}});
    }
  }
  const std::vector<EpisodeOutcome> group = EvaluateCandidates(names, jobs);
  ASSERT_EQ(group.size(), jobs.size());
  int pruned = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const EpisodeOutcome alone = EvaluateCandidate(*jobs[i].base, names, jobs[i].values,
                                                   jobs[i].bound);
    EXPECT_EQ(group[i].status, alone.status) << i;
    EXPECT_EQ(group[i].cost, alone.cost) << i;
    EXPECT_EQ(group[i].ise, alone.ise) << i;
    EXPECT_EQ(group[i].effort, alone.effort) << i;
    EXPECT_EQ(group[i].violation, alone.violation) << i;
    EXPECT_EQ(group[i].rhs_evaluations, alone.rhs_evaluations) << i;
    pruned += alone.status == sim::EpisodeStatus::kPruned;
  }
  EXPECT_GT(pruned, 0);
  EXPECT_TRUE(EvaluateCandidates(names, {}).empty());
}

TEST(ConstraintsTest, AThreadTakesItsShareOfJobsUpToTwiceTheLanes) {
  const size_t most = 2 * static_cast<size_t>(sim::EpisodeLanes());
  EXPECT_EQ(CandidateGroupSize(30, 2), std::min<size_t>(15, most));
  EXPECT_EQ(CandidateGroupSize(3, 2), 2u);
  EXPECT_EQ(CandidateGroupSize(1, 8), 1u);
  EXPECT_EQ(CandidateGroupSize(0, 2), 1u);
  EXPECT_EQ(CandidateGroupSize(1000, 1), most);
  EXPECT_EQ(CandidateGroupSize(5, 0), std::min<size_t>(5, most));  // no threads counts as one
}

TEST(ConstraintsTest, AConstraintIsValidatedWhereItIsWritten) {
  const auto error = [](const std::string& text) { return testing::SpecProblem(text, "c.textproto"); };
  EXPECT_EQ(error("constraint { max: 1 }"),
            "c.textproto: constraint[0].kind: must be given: THRUSTER_USAGE, SATURATED_TIME, "
            "SETTLING_TIME or FOOTPRINT");
  EXPECT_EQ(error("constraint { kind: SETTLING_TIME }"),
            "c.textproto: constraint[0].max = 0: must be finite and > 0");
  EXPECT_THAT(error("constraint { kind: SETTLING_TIME max: inf }"), HasSubstr("constraint[0].max = inf"));
  EXPECT_EQ(error("constraint { kind: FOOTPRINT axis: X max: 1 }"),
            "c.textproto: constraint[0].axis: FOOTPRINT is of the position, not of an axis: "
            "leave it out");
  EXPECT_EQ(error("constraint { kind: THRUSTER_USAGE max: 1 }"),
            "c.textproto: constraint[0].kind = THRUSTER_USAGE: needs thrusters.max_force on some "
            "axis");
  EXPECT_EQ(error("thrusters { max_force: [1, 0, 1] }\n"
                  "constraint { kind: SETTLING_TIME max: 9 }\n"
                  "constraint { kind: SATURATED_TIME axis: Y max: 1 }"),
            "c.textproto: constraint[1].axis = Y: has no thrusters.max_force: its thruster usage "
            "has no limit to measure against");
  // An axis number the schema does not declare (a config built in code; the text parser refuses
  // it first) is refused, not used as an index.
  pb::RunConfig config;
  pb::Constraint* c = config.add_constraint();
  c->set_kind(pb::SETTLING_TIME);
  c->set_max(1);
  c->set_axis(static_cast<pb::Axis>(77));
  auto spec77 = ToEpisodeSpec(config, "code");
  ASSERT_FALSE(spec77.ok());
  EXPECT_EQ(spec77.status().message(),
            "code: constraint[0].axis = 77: must be X, Y or PSI (or left out: every axis)");
  // Without an axis, the thruster kinds take the axes that have a limit.
  const sim::EpisodeSpec spec =
      Spec("thrusters { max_force: [1, 0, 1] }\nconstraint { kind: THRUSTER_USAGE max: 1 }");
  ASSERT_EQ(spec.constraints.size(), 2u);
  EXPECT_EQ(spec.constraints[0].axis, 0);
  EXPECT_EQ(spec.constraints[1].axis, 2);
}

}  // namespace
}  // namespace dptune
