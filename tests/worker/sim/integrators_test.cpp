// Integrators against an exact solution: x' = A x with A = [[-a, -w], [w, -a]], whose matrix
// exponential is e^{-a t} R(w t).
#include <cmath>

#include <gtest/gtest.h>

#include "worker/sim/integrators.hpp"

namespace dptune::sim {
namespace {

using V2 = Eigen::Matrix<double, 2, 1>;
constexpr double kA = 0.3, kW = 2.0;

struct Linear {
  int evaluations = 0;
  void operator()(double, const V2& x, V2& dxdt) {
    ++evaluations;
    dxdt << -kA * x[0] - kW * x[1], kW * x[0] - kA * x[1];
  }
};

V2 Exact(double t) {
  const double decay = std::exp(-kA * t);
  return {decay * std::cos(kW * t), decay * std::sin(kW * t)};  // from x(0) = (1, 0)
}

double Rk4Error(double dt, double t_end) {
  Linear sys;
  FixedStepDriver<2> driver(dt);
  driver.Start(sys, 0.0, V2(1.0, 0.0));
  while (driver.t() < t_end) driver.Step(sys, t_end);
  return (driver.x() - Exact(t_end)).norm();
}

// Fourth order: halving dt divides the global error by 2^4 = 16. The asymptotic ratio is reached
// to within ~5 % at these step sizes (the next error term is O(dt^5)).
TEST(IntegratorsTest, Rk4ErrorFallsSixteenfoldWhenStepHalves) {
  const double e1 = Rk4Error(0.02, 5.0);
  const double e2 = Rk4Error(0.01, 5.0);
  const double e3 = Rk4Error(0.005, 5.0);
  EXPECT_NEAR(e1 / e2, 16.0, 0.8);
  EXPECT_NEAR(e2 / e3, 16.0, 0.8);
}

// RK4 steps are clipped so the driver lands exactly on t_limit.
TEST(IntegratorsTest, Rk4LandsOnLimit) {
  Linear sys;
  FixedStepDriver<2> driver(0.3);
  driver.Start(sys, 0.0, V2(1.0, 0.0));
  while (driver.t() < 1.0) driver.Step(sys, 1.0);
  EXPECT_EQ(driver.t(), 1.0);
  // h = 0.3 with w = 2 (h w = 0.6): RK4's error is ~(h w)^5 / 120 per step, a few 1e-3 in all.
  EXPECT_LT((driver.x() - Exact(1.0)).norm(), 5e-3);
}

// Dormand-Prince meets its tolerance: the global error over 10 s (about 3 oscillations) stays
// within a small multiple of the requested local tolerance (global error accumulates over the
// steps, so 20x the tolerance is the bound; ode45-style codes typically land within 1-10x), and a
// tighter tolerance gives a smaller error. With I control (pi_beta 0) or PI control.
void ExpectDormandPrinceMeetsTolerance(double pi_beta) {
  double previous_error = 1.0;
  for (double rtol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    Linear sys;
    AdaptiveOptions options;
    options.rtol = rtol;
    options.atol = rtol * 1e-3;
    options.pi_beta = pi_beta;
    AdaptiveDriver<2> driver(options);
    driver.Start(sys, 0.0, V2(1.0, 0.0));
    double worst = 0.0;
    while (driver.t() < 10.0) {
      ASSERT_EQ(driver.Step(sys, 10.0), StepOutcome::kAccepted);
      worst = std::max(worst, (driver.x() - Exact(driver.t())).norm());
    }
    EXPECT_EQ(driver.t(), 10.0);
    EXPECT_LT(worst, 20.0 * rtol) << "rtol " << rtol;
    EXPECT_LT(worst, previous_error) << "rtol " << rtol;
    previous_error = worst;
    EXPECT_EQ(sys.evaluations, driver.rhs_evaluations());
  }
}

TEST(IntegratorsTest, DormandPrinceMeetsTolerance) { ExpectDormandPrinceMeetsTolerance(0.0); }

TEST(IntegratorsTest, DormandPrinceWithPiControlMeetsTolerance) {
  ExpectDormandPrinceMeetsTolerance(kPiBeta);
}

// Where the step size is limited by stability, not accuracy (x' = -200 x long after the
// transient: Dormand-Prince's stability bound is h ~ 3.3 / 200), the I control's steps grow past
// the bound and are rejected over and over; PI control damps that. Measured: 198 rejected steps
// with I control, 2 with PI.
TEST(IntegratorsTest, PiControlRejectsFewerStabilityLimitedSteps) {
  using V1 = Eigen::Matrix<double, 1, 1>;
  auto decay = [](double, const V1& x, V1& dxdt) { dxdt = -200.0 * x; };
  auto rejected = [&](double beta) {
    AdaptiveOptions options;
    options.rtol = 1e-6;
    options.atol = 1e-9;
    options.pi_beta = beta;
    AdaptiveDriver<1> driver(options);
    driver.Start(decay, 0.0, V1(1.0));
    while (driver.t() < 20.0) EXPECT_EQ(driver.Step(decay, 20.0), StepOutcome::kAccepted);
    return driver.rejected_steps();
  };
  const int64_t i = rejected(0.0), pi = rejected(kPiBeta);
  EXPECT_LT(pi * 4, i);
}

// Dense output between steps is 4th-order accurate: at rtol 1e-9 the interpolated values inside
// steps are as good as the step endpoints (within 20x tolerance).
TEST(IntegratorsTest, DormandPrinceDenseOutput) {
  Linear sys;
  AdaptiveOptions options;
  options.rtol = 1e-9;
  options.atol = 1e-12;
  AdaptiveDriver<2> driver(options);
  driver.Start(sys, 0.0, V2(1.0, 0.0));
  double worst = 0.0;
  int samples = 0;
  while (driver.t() < 10.0) {
    ASSERT_EQ(driver.Step(sys, 10.0), StepOutcome::kAccepted);
    for (double theta : {0.1, 0.37, 0.5, 0.81}) {
      const double t = driver.t_prev() + theta * (driver.t() - driver.t_prev());
      worst = std::max(worst, (driver.Interpolate(t) - Exact(t)).norm());
      ++samples;
    }
  }
  EXPECT_GT(samples, 40);
  EXPECT_LT(worst, 2e-8);
}

// A step-size underflow is reported, not looped on: a right-hand side that is NaN everywhere
// but at the start makes every trial step fail.
TEST(IntegratorsTest, UnderflowIsReported) {
  auto bad = [](double t, const V2& x, V2& dxdt) {
    dxdt = t == 0.0 ? V2(-x) : V2::Constant(std::nan(""));
  };
  AdaptiveDriver<2> driver(AdaptiveOptions{});
  driver.Start(bad, 0.0, V2(1.0, 0.0));
  EXPECT_EQ(driver.Step(bad, 1.0), StepOutcome::kStepSizeUnderflow);
}

}  // namespace
}  // namespace dptune::sim
