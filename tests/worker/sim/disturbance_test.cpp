// b(t) itself (worker/sim/disturbance): which phase is active when (step changes at their start
// times, before the first start the first phase), each phase's constant plus its sinusoids on
// their own axes, and no phases = no disturbance. The tables of Disturbance::Sample have their
// own test (disturbance_table_test.cpp).

#include "worker/sim/disturbance.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace dptune::sim {
namespace {

// Section 5.3's kind of scenario: a constant current, then at t = 300 s a step to another
// constant plus a slow sinusoid on y and one on the heading.
Disturbance TwoPhases() {
  Disturbance d;
  DisturbancePhase calm;
  calm.start_time_s = 0.0;
  calm.constant = Vec3(0.01, -0.02, 0.0);
  DisturbancePhase gust;
  gust.start_time_s = 300.0;
  gust.constant = Vec3(0.05, 0.0, 0.001);
  gust.sinusoids = {{1, 0.03, 0.01, 0.5}, {2, 0.002, 0.05, 0.0}};
  d.phases = {calm, gust};
  return d;
}

TEST(DisturbanceTest, ThePhaseOfATimeIsTheLastThatHasStarted) {
  const Disturbance d = TwoPhases();
  EXPECT_EQ(d.PhaseAt(-1.0), 0) << "before the first start: the first phase";
  EXPECT_EQ(d.PhaseAt(0.0), 0);
  EXPECT_EQ(d.PhaseAt(299.999), 0);
  EXPECT_EQ(d.PhaseAt(300.0), 1) << "a phase is active from its start time on";
  EXPECT_EQ(d.PhaseAt(1e9), 1);
}

TEST(DisturbanceTest, EachPhaseIsItsConstantPlusItsSinusoidsOnTheirAxes) {
  const Disturbance d = TwoPhases();
  // Phase 0 has no sinusoids: exactly its constant at any time.
  EXPECT_EQ(d.At(123.4), Vec3(0.01, -0.02, 0.0));
  // Phase 1 at t: the sums written out. 1e-15 absolute: one sin each, rounding only.
  const double t = 412.5;
  const double y = 0.03 * std::sin(2.0 * std::numbers::pi * 0.01 * t + 0.5);
  const double psi = 0.001 + 0.002 * std::sin(2.0 * std::numbers::pi * 0.05 * t);
  const Vec3 b = d.At(t);
  EXPECT_EQ(b[0], 0.05) << "no sinusoid on x: the constant exactly";
  EXPECT_NEAR(b[1], y, 1e-15);
  EXPECT_NEAR(b[2], psi, 1e-15);
  EXPECT_EQ(Disturbance::EvaluateDirect(d.phases[1], t), b) << "no table: At is the direct sum";
}

TEST(DisturbanceTest, TheStepChangeIsExactAtItsStartTime) {
  Disturbance d = TwoPhases();
  const double before = std::nextafter(300.0, 0.0);
  EXPECT_EQ(d.At(before), Vec3(0.01, -0.02, 0.0));
  EXPECT_EQ(d.At(300.0), Disturbance::EvaluateDirect(d.phases[1], 300.0));
  // The same with tables built: the boundary does not move and the table ends there.
  d.Sample(1500.0);
  ASSERT_NE(d.phases[1].sampled, nullptr);
  EXPECT_EQ(d.At(before), Vec3(0.01, -0.02, 0.0));
  EXPECT_NEAR((d.At(300.0) - Disturbance::EvaluateDirect(d.phases[1], 300.0)).norm(), 0.0, 1e-14)
      << "the table's first node is the exact value";
}

TEST(DisturbanceTest, NoPhasesIsNoDisturbance) {
  const Disturbance none;
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(none.At(0.0), Vec3::Zero());
  EXPECT_EQ(none.At(1e6), Vec3::Zero());
}

}  // namespace
}  // namespace dptune::sim
