// Whole episodes: determinism, integrators agree, disturbances, failure statuses.
#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "worker/sim/episode.hpp"

namespace dptune::sim {
namespace {

TEST(EpisodeTest, PaperEpisodeIsDeterministic) {
  const EpisodeSpec spec;  // the defaults are the paper's Section 5.1 set-up
  const EpisodeResult a = RunEpisode(spec);
  const EpisodeResult b = RunEpisode(spec);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a.ise, b.ise);  // bit for bit
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_EQ(a.t_end, 1500.0);
  EXPECT_GT(a.ise, 0.0);
  EXPECT_EQ(a.cost(), a.ise);
}

// Dormand-Prince at rtol 1e-6 and RK4 at dt = 0.01 s solve the same closed loop: the ISE agrees to
// about the DP tolerance (RK4's global error at 0.01 s is ~1e-9 here). 1e-5 relative is the bound.
TEST(EpisodeTest, IntegratorsAgreeOnPaperEpisode) {
  EpisodeSpec dp;
  EpisodeSpec rk4;
  rk4.integrator.kind = IntegratorKind::kRk4;
  rk4.integrator.dt = 0.01;
  const EpisodeResult a = RunEpisode(dp);
  const EpisodeResult b = RunEpisode(rk4);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_NEAR(a.ise, b.ise, 1e-5 * b.ise);
  EXPECT_NEAR(a.itae, b.itae, 1e-5 * b.itae);
  EXPECT_NEAR(a.effort, b.effort, 1e-5 * b.effort);
  EXPECT_EQ(b.rhs_evaluations, 1 + 4 * 150000);
}

TEST(EpisodeTest, TrajectoryGridAndLastSample) {
  EpisodeSpec spec;
  spec.scenario.t_final_s = 10.0;
  EpisodeOptions options;
  options.record_trajectory = true;
  const EpisodeResult r = RunEpisode(spec, options);
  ASSERT_EQ(r.trajectory.t.size(), 1001u);
  EXPECT_EQ(r.trajectory.t.front(), 0.0);
  EXPECT_NEAR(r.trajectory.t.back(), 10.0, 1e-12);
  EXPECT_EQ(r.trajectory.q.front(), spec.scenario.initial_q);
  // tau(0) from the law at the initial state is nonzero (the ship is 14 m off).
  EXPECT_GT(r.trajectory.tau.front().norm(), 0.0);
}

// A recorded trajectory is bounded in memory whatever t_final_s is (issue 12: t_final_s: 1e6 in
// `simulate` grew to 9 GB): 30,000 s at the requested 0.01 s would be 3,000,001 samples; it is
// recorded on the coarser grid 30000 / 200000 = 0.15 s, ending exactly at t_final.
TEST(EpisodeTest, TrajectoryHasAtMostTheSampleLimit) {
  EXPECT_EQ(SampleInterval(0.01, 1500.0), 0.01);  // the paper's episode keeps its grid
  EXPECT_EQ(SampleInterval(0.01, 30000.0), 0.15);
  EpisodeSpec spec;
  spec.scenario.t_final_s = 30000;
  EpisodeOptions options;
  options.record_trajectory = true;
  const EpisodeResult r = RunEpisode(spec, options);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(static_cast<int64_t>(r.trajectory.t.size()), kMaxTrajectorySamples);
  EXPECT_NEAR(r.trajectory.t.back(), 30000.0, 1e-6);  // i * 0.15 rounds by ~1e-12 relative
  EXPECT_NEAR(r.trajectory.t[1], 0.15, 1e-15);
}

// A step change of the disturbance at T = 300 s: the episode integrates up to the switch, so the
// result equals the one of two separate phases exactly at the switch time; the controller brings
// the ship back after the step (integral action).
TEST(EpisodeTest, StepChangeOfDisturbance) {
  EpisodeSpec spec;
  spec.scenario.initial_q = {0, 0, 0};
  spec.scenario.t_final_s = 6000;
  spec.disturbance.phases.push_back({0.0, Vec3(0.001, 0.0, 0.0), {}, nullptr});
  DisturbancePhase stronger{3000.0, Vec3(0.003, -0.002, 0.0005), {}, nullptr};
  stronger.sinusoids.push_back({1, 0.0005, 0.002, 0.3});
  spec.disturbance.phases.push_back(stronger);
  EpisodeOptions options;
  options.record_trajectory = true;
  options.sample_interval_s = 1.0;
  const EpisodeResult r = RunEpisode(spec, options);
  ASSERT_TRUE(r.ok());
  double before = 0.0, after_peak = 0.0;
  for (size_t i = 0; i < r.trajectory.t.size(); ++i) {
    const double dev = r.trajectory.q[i].head<2>().norm();
    if (r.trajectory.t[i] > 2900 && r.trajectory.t[i] <= 3000) before = std::max(before, dev);
    if (r.trajectory.t[i] > 3000) after_peak = std::max(after_peak, dev);
  }
  // Settled before the step (< 5 mm), pushed off by the step (> 2 cm), back within 2 cm at the end
  // (the sinusoidal part keeps a small forced oscillation of the order of 1 cm).
  EXPECT_LT(before, 5e-3);
  EXPECT_GT(after_peak, 2e-2);
  EXPECT_LT(r.trajectory.q.back().head<2>().norm(), 2e-2);
}

TEST(EpisodeTest, AbsurdGainsGiveStatusNotCrash) {
  EpisodeSpec spec;
  spec.controller.gains.kp = {-5.0, -5.0, -5.0};  // negative damping: unstable
  const EpisodeResult r = RunEpisode(spec);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.status == EpisodeStatus::kDiverged || r.status == EpisodeStatus::kNonFinite)
      << ToString(r.status);
  EXPECT_TRUE(std::isinf(r.cost()));
  EXPECT_LT(r.t_end, 1500.0);
}

TEST(EpisodeTest, DestabilisingDisturbanceIsDiverged) {
  EpisodeSpec spec;
  spec.disturbance.phases.push_back({0.0, Vec3(1e7, 0, 0), {}, nullptr});
  const EpisodeResult r = RunEpisode(spec);
  EXPECT_EQ(r.status, EpisodeStatus::kDiverged);
  EXPECT_TRUE(std::isinf(r.cost()));
}

TEST(EpisodeTest, TooManySteps) {
  EpisodeSpec spec;
  spec.integrator.max_steps = 10;
  const EpisodeResult r = RunEpisode(spec);
  EXPECT_EQ(r.status, EpisodeStatus::kTooManySteps);
  EXPECT_EQ(r.steps, 10);
}

TEST(EpisodeTest, StiffGainsHitAStepLimitNotAHang) {
  EpisodeSpec spec;
  spec.controller.gains.kp = {1e9, 1e9, 1e9};
  spec.integrator.max_steps = 20000;
  const EpisodeResult r = RunEpisode(spec);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(std::isinf(r.cost()));
}

// The wrapped cost sees psi = 4 rad as 4 - 2 pi; the law (and so the trajectory) is the same. The
// cost states take part in the step-size control, so the steps (and the last bits) differ: the
// effort agrees to the integration tolerance (1e-6 relative).
TEST(EpisodeTest, WrapHeadingChangesOnlyTheCost) {
  EpisodeSpec plain;
  EpisodeSpec wrapped;
  wrapped.cost.wrap_heading = true;
  const EpisodeResult a = RunEpisode(plain);
  const EpisodeResult b = RunEpisode(wrapped);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_NEAR(a.effort, b.effort, 1e-6 * a.effort);
  // |wrap(e)| <= |e| and the heading starts 4 rad off, so the wrapped ISE is smaller (by the
  // heading part, several units: the x/y part dominates the total).
  EXPECT_LT(b.ise, a.ise - 1.0);
}

// Exact pruning (issue 14): with a cost bound, the episode stops after the first accepted step at
// which the bounded integral reaches it, with every step before it the same as the full
// episode's; without one (or above the full value) it is the full episode, bit for bit.
TEST(EpisodeTest, ACostBoundStopsTheEpisodeWhereTheIntegralReachesIt) {
  for (const bool limited : {false, true}) {
    EpisodeSpec spec;
    if (limited) spec.thrusters.max_force = Vec3(0.02, 0.02, 0.002);  // the thruster layout
    const EpisodeResult full = RunEpisode(spec);
    ASSERT_TRUE(full.ok());
    struct Case {
      CostIntegral on;
      double full_value;
    };
    for (const Case c : {Case{CostIntegral::kSquaredError, full.ise},
                         Case{CostIntegral::kAbsoluteError, full.iae},
                         Case{CostIntegral::kTimeAbsoluteError, full.itae},
                         Case{CostIntegral::kControlEffort, full.effort}}) {
      EpisodeOptions options;
      options.bound_on = c.on;
      options.cost_bound = 0.5 * c.full_value;
      const EpisodeResult pruned = RunEpisode(spec, options);
      ASSERT_EQ(pruned.status, EpisodeStatus::kPruned) << static_cast<int>(c.on);
      const double reached = std::array{pruned.ise, pruned.iae, pruned.itae,
                                        pruned.effort}[static_cast<size_t>(c.on)];
      EXPECT_GE(reached, options.cost_bound * (1 + kPruneMargin));
      EXPECT_LE(reached, c.full_value);
      EXPECT_LT(pruned.t_end, 1500.0);
      EXPECT_LT(pruned.rhs_evaluations, full.rhs_evaluations);
      EXPECT_TRUE(std::isfinite(pruned.cost()));
      EXPECT_LE(pruned.total_decrease, 1e-3 * kPruneMargin * reached);
      // A bound the episode never reaches changes nothing.
      options.cost_bound = std::nextafter(c.full_value, 1e300);
      const EpisodeResult above = RunEpisode(spec, options);
      EXPECT_EQ(above.status, EpisodeStatus::kOk);
      EXPECT_EQ(above.ise, full.ise);
      EXPECT_EQ(above.rhs_evaluations, full.rhs_evaluations);
    }
  }
}

// The premise of pruning: a running cost integral does not decrease over accepted steps. The
// integrands are >= 0, but Dormand-Prince weighs one stage negatively (b5 = -2187/6784) and its
// sums round, so a step can lower an integral by rounding: with thruster limits the effort dips
// by ~1e-16 in a few steps (1e-14 of its value). Over gains across the shipped boxes, each layout
// and each integral, the dips add up to less than 1e-3 of kPruneMargin (1e-12 of the value): the
// margin by which an episode must pass its bound before it stops is 1000x what rounding takes.
TEST(EpisodeTest, RunningCostIntegralsDipOnlyByRounding) {
  for (int variant = 0; variant < 3; ++variant) {
    for (double k : {0.001, 0.05, 1.0, 4.0, 10.0}) {
      EpisodeSpec spec;
      if (variant >= 1) spec.thrusters.max_force = Vec3(0.02, 0.02, 0.002);
      if (variant == 2) spec.thrusters.max_rate = Vec3(0.01, 0.01, 0.001);
      spec.controller.gains.kq = Vec3(k, 10.0 / (1.0 + k), k);
      for (const CostIntegral on : {CostIntegral::kSquaredError, CostIntegral::kAbsoluteError,
                                    CostIntegral::kTimeAbsoluteError, CostIntegral::kControlEffort}) {
        EpisodeOptions options;
        options.bound_on = on;
        const EpisodeResult r = RunEpisode(spec, options);
        const double final_value =
            std::array{r.ise, r.iae, r.itae, r.effort}[static_cast<size_t>(on)];
        EXPECT_LE(r.total_decrease, 1e-3 * kPruneMargin * final_value)
            << "variant " << variant << " k " << k << " integral " << static_cast<int>(on)
            << ": " << r.decreasing_steps << " steps down";
      }
    }
  }
}

// cost.weights (issue 16): per-axis weights of the error in ISE, IAE and ITAE. (1, 1, 1) is the
// paper's episode bit for bit; one weight per axis splits the cost into the axes' own integrals,
// which add up to the unweighted one within the integrator's accuracy (the cost integrals are
// states of the error-controlled ODE, so each weighting takes slightly different steps: 1e-5
// relative is ten times the tolerance rtol = 1e-6 gives the paper's ISE against RK4).
TEST(EpisodeTest, CostWeightsWeighEachAxisError) {
  const EpisodeSpec paper;
  const EpisodeResult plain = RunEpisode(paper);
  EpisodeSpec ones = paper;
  ones.cost.weights = Vec3(1.0, 1.0, 1.0);
  const EpisodeResult same = RunEpisode(ones);
  EXPECT_EQ(same.ise, plain.ise);
  EXPECT_EQ(same.itae, plain.itae);
  EXPECT_EQ(same.rhs_evaluations, plain.rhs_evaluations);
  Vec3 ise_axis, iae_axis;
  for (int axis = 0; axis < 3; ++axis) {
    EpisodeSpec one = paper;
    one.cost.weights = Vec3::Unit(axis);
    const EpisodeResult r = RunEpisode(one);
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r.ise, 0.0) << axis;
    ise_axis[axis] = r.ise;
    iae_axis[axis] = r.iae;
  }
  EXPECT_NEAR(ise_axis.sum(), plain.ise, 1e-5 * plain.ise);
  EXPECT_NEAR(iae_axis.sum(), plain.iae, 1e-5 * plain.iae);
  EpisodeSpec heavy_heading = paper;
  heavy_heading.cost.weights = Vec3(1.0, 1.0, 100.0);
  const double weighted = ise_axis.x() + ise_axis.y() + 100.0 * ise_axis.z();
  EXPECT_NEAR(RunEpisode(heavy_heading).ise, weighted, 1e-5 * weighted);
}

}  // namespace
}  // namespace dptune::sim
