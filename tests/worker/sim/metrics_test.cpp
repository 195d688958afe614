// Step metrics against responses with known answers (MATLAB stepinfo semantics).
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "worker/sim/metrics.hpp"

namespace dptune::sim {
namespace {

struct Signal {
  std::vector<double> t, y;
};

template <class F>
Signal Sample(F f, double t_end, double dt) {
  Signal s;
  const auto n = static_cast<int>(std::lround(t_end / dt));
  for (int i = 0; i <= n; ++i) {
    s.t.push_back(i * dt);
    s.y.push_back(f(i * dt));
  }
  return s;
}

// First-order lag y = 1 - exp(-t/tau): rise time tau ln 9, settling time tau ln 50 (= 3.91 tau).
// Linear interpolation on a 0.01 s grid is exact to O(dt^2 y'') ~ 1e-6 s here; tolerance 1e-4 s.
TEST(MetricsTest, FirstOrderLag) {
  const double tau = 10.0;
  const Signal s = Sample([&](double t) { return 1.0 - std::exp(-t / tau); }, 40 * tau, 0.01);
  const StepInfo info = ComputeStepInfo(s.t, s.y);
  EXPECT_NEAR(info.rise_time_s, tau * std::log(9.0), 1e-4);
  EXPECT_NEAR(info.settling_time_s, tau * std::log(50.0), 1e-4);
  EXPECT_NEAR(info.overshoot_pct, 0.0, 1e-9);
  EXPECT_NEAR(info.undershoot_pct, 0.0, 1e-9);
  EXPECT_NEAR(info.final_value, 1.0, 1e-9);
}

// The same response going down from 5 to 3 has the same times (the change's direction and
// offset must not matter).
TEST(MetricsTest, DownwardStepWithOffset) {
  const double tau = 4.0;
  const Signal s =
      Sample([&](double t) { return 5.0 - 2.0 * (1.0 - std::exp(-t / tau)); }, 40 * tau, 0.01);
  const StepInfo info = ComputeStepInfo(s.t, s.y);
  EXPECT_NEAR(info.rise_time_s, tau * std::log(9.0), 1e-4);
  EXPECT_NEAR(info.settling_time_s, tau * std::log(50.0), 1e-4);
  EXPECT_NEAR(info.initial_value, 5.0, 1e-12);
}

// Underdamped second order (zeta = 0.3, wn = 1): overshoot 100 exp(-zeta pi / sqrt(1-zeta^2)).
// Sampled at 0.001 s the peak is found to O(dt^2) = 1e-6 relative; tolerance 1e-3 %.
TEST(MetricsTest, UnderdampedSecondOrderOvershoot) {
  const double zeta = 0.3, wd = std::sqrt(1 - zeta * zeta);
  auto y = [&](double t) {
    return 1.0 - std::exp(-zeta * t) * (std::cos(wd * t) + zeta / wd * std::sin(wd * t));
  };
  const Signal s = Sample(y, 80.0, 0.001);
  const StepInfo info = ComputeStepInfo(s.t, s.y);
  EXPECT_NEAR(info.overshoot_pct, 100.0 * std::exp(-zeta * std::numbers::pi / wd), 1e-3);
  EXPECT_NEAR(info.undershoot_pct, 0.0, 1e-9);
  // Settling: the envelope exp(-zeta t)/wd crosses 2 % near t = 13.2 s; the response's last exit
  // is within one half-period (pi/wd = 3.3 s) before that.
  EXPECT_GT(info.settling_time_s, 13.2 - 3.3);
  EXPECT_LT(info.settling_time_s, 13.2);
}

// A non-minimum-phase response y = 1 - e^{-t}(1 + 1.5 t) first dips to 1 - 1.5 e^{-1/3} at
// t = 1/3: undershoot 100 (1.5 e^{-1/3} - 1) = 7.4797 %.
TEST(MetricsTest, Undershoot) {
  const Signal s = Sample([](double t) { return 1.0 - std::exp(-t) * (1.0 + 1.5 * t); }, 60, 0.001);
  const StepInfo info = ComputeStepInfo(s.t, s.y);
  EXPECT_NEAR(info.undershoot_pct, 100.0 * (1.5 * std::exp(-1.0 / 3.0) - 1.0), 1e-4);
  EXPECT_NEAR(info.overshoot_pct, 0.0, 1e-9);
}

TEST(MetricsTest, NoChangeGivesNaN) {
  const std::vector<double> t{0, 1, 2}, y{3, 3, 3};
  const StepInfo info = ComputeStepInfo(t, y);
  EXPECT_TRUE(std::isnan(info.rise_time_s));
  EXPECT_TRUE(std::isnan(info.settling_time_s));
  EXPECT_EQ(info.final_value, 3.0);
}

TEST(MetricsTest, CrossingsAreInterpolatedLinearly) {
  // A ramp from 0 to 1 between t = 2 and t = 3: the 10 % / 90 % levels are crossed at 2.1 / 2.9,
  // and the response enters the 2 % band (0.98) at 2.98.
  const std::vector<double> t{0, 1, 2, 3}, y{0, 0, 0, 1};
  const StepInfo info = ComputeStepInfo(t, y);
  EXPECT_NEAR(info.settling_time_s, 2.98, 1e-12);
  EXPECT_NEAR(info.rise_time_s, 0.8, 1e-12);
}

// The DP footprint (issue 13, item 8) on tracks with known answers. A vessel circling its
// set-point at radius r: every error is r. Sample statistics are exact up to rounding (1e-12).
TEST(FootprintTest, ACircleAroundTheSetPointHasItsRadiusEverywhere) {
  std::vector<double> t, x, y, psi;
  for (int i = 0; i <= 1000; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 1000.0;
    t.push_back(i * 0.1);
    x.push_back(5.0 + 2.0 * std::cos(a));
    y.push_back(-3.0 + 2.0 * std::sin(a));
    psi.push_back(0.5 + 2.0 * std::numbers::pi);  // one turn more than the set-point: 0 error
  }
  const double setpoint[3] = {5.0, -3.0, 0.5};
  const Footprint f = ComputeFootprint(t, x, y, psi, setpoint, 0.0);
  EXPECT_NEAR(f.mean_position_error, 2.0, 1e-12);
  EXPECT_NEAR(f.max_position_error, 2.0, 1e-12);
  EXPECT_NEAR(f.radius95, 2.0, 1e-12);
  EXPECT_NEAR(f.max_heading_error, 0.0, 1e-12);
  EXPECT_EQ(f.samples, 1001);
}

// Errors 1, 2, ..., 100 m after t = 50 (and 1000 m before, which must not count): mean 50.5,
// max 100, nearest-rank 95th percentile 95; heading errors wrap (3 pi - 0.1 is 0.1 from pi).
TEST(FootprintTest, OnlyTheSamplesAfterSettlingCountAndThePercentileIsNearestRank) {
  std::vector<double> t, x, y, psi;
  for (int i = 0; i < 150; ++i) {
    t.push_back(i);
    const bool settled = i >= 50;
    x.push_back(settled ? static_cast<double>(i - 49) : 1000.0);
    y.push_back(0.0);
    psi.push_back(settled ? 3.0 * std::numbers::pi - 0.1 : 3.0);
  }
  const double setpoint[3] = {0.0, 0.0, std::numbers::pi};
  const Footprint f = ComputeFootprint(t, x, y, psi, setpoint, 49.5);
  EXPECT_EQ(f.from_s, 50.0);
  EXPECT_EQ(f.samples, 100);
  EXPECT_NEAR(f.mean_position_error, 50.5, 1e-12);
  EXPECT_EQ(f.max_position_error, 100.0);
  EXPECT_EQ(f.radius95, 95.0);
  EXPECT_NEAR(f.mean_heading_error, 0.1, 1e-12);
  EXPECT_NEAR(f.max_heading_error, 0.1, 1e-12);
  // A window that starts after the last sample keeps the last sample.
  EXPECT_EQ(ComputeFootprint(t, x, y, psi, setpoint, 1e9).samples, 1);
}

}  // namespace
}  // namespace dptune::sim
