// Sea states (JONSWAP, slow drift, current, wind), the Section 5.3 scenarios, and thruster limits.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "config/config.hpp"
#include "config/config_proto.hpp"
#include "worker/sim/episode.hpp"
#include "worker/sim/sea_state.hpp"

namespace dptune::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Trapezoid rule on a geometric grid over [a, b] (independent of the Simpson rule in the code).
template <class F>
double LogTrapezoid(const F& f, double a, double b, int n) {
  const double ratio = std::pow(b / a, 1.0 / n);
  double sum = 0.0, w0 = a, f0 = f(a);
  for (int i = 1; i <= n; ++i) {
    const double w1 = w0 * ratio, f1 = f(w1);
    sum += 0.5 * (f0 + f1) * (w1 - w0);
    w0 = w1;
    f0 = f1;
  }
  return sum;
}

TEST(SeaStateTest, TableCoversCodesZeroToNineWithMidpoints) {
  const auto table = SeaStateTable();
  ASSERT_EQ(table.size(), 10u);
  for (int code = 0; code <= kMaxSeaStateCode; ++code) {
    const SeaStateCode& row = table[code];
    EXPECT_EQ(row.code, code);
    EXPECT_GE(row.hs_m, row.hs_min_m);
    EXPECT_LE(row.hs_m, row.hs_max_m);
    if (code >= 1 && code <= 8) {
      EXPECT_DOUBLE_EQ(row.hs_m, 0.5 * (row.hs_min_m + row.hs_max_m));
    }
  }
  EXPECT_EQ(table[3].hs_m, 0.875);
  EXPECT_EQ(table[4].hs_m, 1.875);
}

// T_p = 2 pi / (0.4 sqrt(g / Hs)): 6.86 s for Hs = 1.875 m, and T_p grows as sqrt(Hs).
TEST(SeaStateTest, PeakPeriodFromHs) {
  EXPECT_NEAR(PeakPeriodFromHs(1.875), 2 * kPi / (0.4 * std::sqrt(9.81 / 1.875)), 1e-12);
  EXPECT_NEAR(PeakPeriodFromHs(1.875), 6.86, 0.01);
  EXPECT_NEAR(PeakPeriodFromHs(4.0) / PeakPeriodFromHs(1.0), 2.0, 1e-12);
}

// Hs = 4 sqrt(m0): the spectrum integrates to Hs^2/16. The test integrates with its own rule
// (trapezoid on 200000 geometric intervals over [0.05, 50] omega_p; its error is < 1e-8 here) and
// adds the exact Pierson-Moskowitz tail above 50 omega_p (gamma^r = 1 there):
// (Hs^2/16) (1 - exp(-1.25 / 50^4)). What remains is the code's normalisation: 1e-6 relative.
TEST(SeaStateTest, JonswapIntegratesToHsSquaredOver16) {
  struct Case {
    double hs, gamma;
  };
  for (const Case c : {Case{0.875, 3.3}, Case{1.875, 3.3}, Case{5.0, 1.0}, Case{3.0, 7.0},
                       Case{11.5, 2.0}}) {
    const JonswapSpectrum s(c.hs, PeakPeriodFromHs(c.hs), c.gamma);
    const double wp = s.peak_frequency();
    const double m0_expected = c.hs * c.hs / 16.0;
    const double body = LogTrapezoid(s, 0.05 * wp, 50.0 * wp, 200000);
    const double tail = m0_expected * (1.0 - std::exp(-1.25 / std::pow(50.0, 4)));
    EXPECT_NEAR(body + tail, m0_expected, 1e-6 * m0_expected) << c.hs << " " << c.gamma;
  }
}

// The normalisation computed by quadrature agrees with the published fit 1 - 0.287 ln(gamma)
// (DNV-RP-C205): within 0.5 % up to gamma = 3.3 (0.24 % there), and 2 % up to gamma = 7, where
// the fit itself is 1.8 % off. gamma = 1 is Pierson-Moskowitz exactly.
TEST(SeaStateTest, NormaliserMatchesPublishedFit) {
  EXPECT_EQ(JonswapSpectrum(2.0, 7.0, 1.0).normaliser(), 1.0);
  for (double gamma : {1.5, 2.0, 3.3, 5.0, 7.0}) {
    const double a = JonswapSpectrum(2.0, 7.0, gamma).normaliser();
    EXPECT_NEAR(a, 1.0 - 0.287 * std::log(gamma), (gamma <= 3.3 ? 0.005 : 0.02) * a) << gamma;
  }
}

// The spectrum peaks at omega_p, and the peak is gamma times (times A_gamma) the PM value.
TEST(SeaStateTest, JonswapPeakAtPeakFrequency) {
  const JonswapSpectrum s(1.875, 6.86, 3.3);
  const double wp = s.peak_frequency();
  EXPECT_GT(s(wp), s(0.97 * wp));
  EXPECT_GT(s(wp), s(1.03 * wp));
  const JonswapSpectrum pm(1.875, 6.86, 1.0);
  EXPECT_NEAR(s(wp) / pm(wp), 3.3 * s.normaliser(), 1e-12);
}

// Newman with a constant drift coefficient: the slowly varying part of R^2 has variance
// 4 m0^2 = (Hs^2/8)^2, exactly, whatever the spectrum. Trapezoid over mu in [0, 20 omega_p] on
// 4000 intervals; the part above 20 omega_p is below 1e-5 (S_R2 falls like mu^-5): 1e-3 relative.
TEST(SeaStateTest, SlowDriftSpectrumIntegratesToSquaredMean) {
  for (double gamma : {1.0, 3.3}) {
    const JonswapSpectrum s(1.875, 6.86, gamma);
    const double wp = s.peak_frequency();
    const int n = 4000;
    const double h = 20.0 * wp / n;
    double sum = 0.5 * (SlowDriftSpectrum(s, 0.0) + SlowDriftSpectrum(s, 20.0 * wp));
    for (int i = 1; i < n; ++i) sum += SlowDriftSpectrum(s, i * h);
    const double expected = 4.0 * s.m0() * s.m0();
    EXPECT_NEAR(sum * h, expected, 1e-3 * expected) << gamma;
  }
}

double SinusoidVariance(const DisturbancePhase& phase, int axis) {
  double v = 0.0;
  for (const Sinusoid& s : phase.sinusoids) {
    if (s.axis == axis) v += 0.5 * s.amplitude * s.amplitude;
  }
  return v;
}

// The expansion's sinusoids carry the part of S_R2 below the cutoff omega_p / 2: 76 % of the
// variance for gamma = 3.3 (docs/sea-states.md), to 2 % with 256 components (the Riemann sum at
// random points inside the bins; measured spread over seeds is below 0.5 %). Their standard
// deviation is then sqrt(0.76) times the mean drift, on every axis.
TEST(SeaStateTest, ExpansionCarriesTheSlowDriftVariance) {
  SeaStateParams p;
  p.code = 4;
  p.wave_direction_rad = 0.6;
  p.components = 256;
  const DisturbancePhase phase = ExpandSeaState(p, 0.0, 0.0);
  ASSERT_EQ(phase.sinusoids.size(), 3u * 256u);
  const Vec3 mean_wave = SeaStateMeanForces(p, 0.0).wave;
  for (int axis = 0; axis < 3; ++axis) {
    const double ratio = SinusoidVariance(phase, axis) / (mean_wave[axis] * mean_wave[axis]);
    EXPECT_NEAR(ratio, 0.76, 0.02) << axis;
  }
  double max_frequency = 0.0;
  for (const Sinusoid& s : phase.sinusoids) max_frequency = std::max(max_frequency, s.frequency_hz);
  const double wp = JonswapSpectrum(1.875, PeakPeriodFromHs(1.875), 3.3).peak_frequency();
  EXPECT_LE(2 * kPi * max_frequency, 0.5 * wp);
}

// Loads checked against hand computations from the documented coefficients (sea_state.hpp):
// force unit m g = 6e6 kg * 9.81 m/s^2, moment unit m g L.
TEST(SeaStateTest, MeanLoadsFromDocumentedCoefficients) {
  const double force_unit = 6.0e6 * 9.81;
  SeaStateParams p;
  p.code = 0;  // no waves, no wind (Hs = 0 -> wind speed 0)
  p.current_speed_mps = 1.0;
  p.current_direction_rad = kPi / 2;  // beam current, heading 0
  SeaStateMeans m = SeaStateMeanForces(p, 0.0);
  EXPECT_NEAR(m.current.y(), 0.5 * 1025 * 1.0 * 457.0 * 0.9 / force_unit, 1e-15);
  EXPECT_NEAR(m.current.x(), 0.0, 1e-18);
  EXPECT_NEAR(m.current.z(), 0.0, 1e-18);
  EXPECT_EQ(m.wave, Vec3::Zero());
  EXPECT_EQ(m.wind, Vec3::Zero());
  // Heading pi/2 with the current towards pi (earth): again beam-on from the body's view, so the
  // body sway force is the same and points to earth -x.
  p.current_direction_rad = kPi;
  m = SeaStateMeanForces(p, kPi / 2);
  EXPECT_NEAR(m.current.x(), -0.5 * 1025 * 457.0 * 0.9 / force_unit, 1e-15);
  EXPECT_NEAR(m.current.y(), 0.0, 1e-15);

  // Head waves of Hs = 2 m: mean drift (Hs^2/8) * 1/2 rho g B cx.
  SeaStateParams w;
  w.hs_m = 2.0;
  w.wind_speed_mps = 0.0;
  m = SeaStateMeanForces(w, 0.0);
  EXPECT_NEAR(m.wave.x(), 0.5 * 0.5 * 1025 * 9.81 * 18.3 * 0.3 / force_unit, 1e-15);
  // Wind from the code's default: U = sqrt(g Hs / 0.21) along the waves.
  w.wind_speed_mps.reset();
  m = SeaStateMeanForces(w, 0.0);
  const double u2 = 9.81 * 2.0 / 0.21;
  EXPECT_NEAR(m.wind.x(), 0.5 * 1.226 * u2 * 250.0 * 0.7 / force_unit, 1e-15);
  // Quadratic in speed and in Hs.
  SeaStateParams w2 = w;
  w2.hs_m = 4.0;
  w2.wind_speed_mps = 0.0;
  w.wind_speed_mps = 0.0;
  EXPECT_NEAR(SeaStateMeanForces(w2, 0.0).wave.x() / SeaStateMeanForces(w, 0.0).wave.x(), 4.0,
              1e-12);
}

// The preset magnitudes stay in the range the paper's controller rejects (1e-4 .. 1e-2 for the
// codes of Section 5.3), the order of the constant b of the simulator's other tests.
TEST(SeaStateTest, PresetMagnitudes) {
  for (int code : {3, 4}) {
    SeaStateParams p;
    p.code = code;
    p.wave_direction_rad = kPi / 2;
    const double b = SeaStateMeanForces(p, 0.0).total().norm();
    EXPECT_GT(b, 1e-4) << code;
    EXPECT_LT(b, 1e-2) << code;
  }
}

TEST(SeaStateTest, SameSeedGivesBitIdenticalDisturbance) {
  SeaStateParams p;
  p.code = 4;
  p.wave_direction_rad = 1.0;
  p.seed = 42;
  Disturbance a, b;
  a.phases.push_back(ExpandSeaState(p, 0.0, 0.0, 0));
  b.phases.push_back(ExpandSeaState(p, 0.0, 0.0, 0));
  for (int i = 0; i < 2000; ++i) {
    const double t = 1.37 * i;
    ASSERT_EQ(a.At(t), b.At(t)) << t;  // bit for bit
  }
}

TEST(SeaStateTest, DifferentSeedsAndStreamsDiffer) {
  SeaStateParams p;
  p.code = 4;
  p.wave_direction_rad = 1.0;
  const DisturbancePhase base = ExpandSeaState(p, 0.0, 0.0, 0);
  p.seed = 2;
  const DisturbancePhase other_seed = ExpandSeaState(p, 0.0, 0.0, 0);
  p.seed = 1;
  const DisturbancePhase other_stream = ExpandSeaState(p, 0.0, 0.0, 1);
  EXPECT_EQ(base.constant, other_seed.constant);  // the means do not depend on the seed
  double diff_seed = 0.0, diff_stream = 0.0, rms = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double t = 1.0 * i;
    const Vec3 b0 = Disturbance::Evaluate(base, t) - base.constant;
    diff_seed = std::max(diff_seed, (Disturbance::Evaluate(other_seed, t) - base.constant - b0).norm());
    diff_stream =
        std::max(diff_stream, (Disturbance::Evaluate(other_stream, t) - base.constant - b0).norm());
    rms += b0.squaredNorm() / 3000;
  }
  // Independent realisations differ by the order of the fluctuation itself.
  EXPECT_GT(diff_seed, std::sqrt(rms));
  EXPECT_GT(diff_stream, std::sqrt(rms));
}

// ---- Section 5.3 -------------------------------------------------------------------------------

struct Window {
  Vec3 mean = Vec3::Zero();
  double peak_distance = 0.0;  // max |(x, y)|
};

Window Stats(const Trajectory& tr, double from, double to) {
  Window w;
  int n = 0;
  for (size_t i = 0; i < tr.t.size(); ++i) {
    if (tr.t[i] <= from || tr.t[i] > to) continue;
    w.mean += tr.q[i];
    w.peak_distance = std::max(w.peak_distance, tr.q[i].head<2>().norm());
    ++n;
  }
  w.mean /= std::max(n, 1);
  return w;
}

// The horizontal offset a controller WITHOUT integral action would keep under the constant part
// of b: e_i = b_i / (c_i (1 + k_p,i k_q,i)) (docs/controllers.md; b in the body frame = earth frame
// at the set-point heading 0). It is the scale of the deviation the integral action must remove.
double ProportionalOffset(const EpisodeSpec& spec, const Vec3& b) {
  const ControllerGains& g = spec.controller.gains;
  double sq = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double e = b[i] / (g.c[i] * (1.0 + g.kp[i] * g.kq[i]));
    sq += e * e;
  }
  return std::sqrt(sq);
}

EpisodeSpec LoadSpec(const std::string& name) {
  const std::string path = std::string(DPTUNE_SOURCE_DIR) + "/configs/" + name;
  auto config = LoadConfigFile(path);
  EXPECT_TRUE(config.ok()) << config.status().message();
  auto spec = ToEpisodeSpec(*config, path);
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  return *spec;
}

// The bounds: over the last 300 s of each phase the mean position error is below 10 % of the
// offset a proportional-only controller would keep under that phase's mean load (the integral
// action has removed 90 % of it; without integral action the mean error equals that offset; the
// slowly varying drift keeps a residue, with these seeds 20-55 % of the bound), and right after
// the change the vessel is pushed off by more than 25 % of the offset the step in the mean load
// would cause (measured 75-90 %: the change is felt, a disturbance that does nothing fails). The
// slowly varying part is random; the seeds are fixed in the configs.
void CheckReturnsAfterEachChange(const std::string& config) {
  const EpisodeSpec spec = LoadSpec(config);
  ASSERT_EQ(spec.disturbance.phases.size(), 2u);
  const DisturbancePhase& first = spec.disturbance.phases[0];
  const DisturbancePhase& second = spec.disturbance.phases[1];
  EXPECT_FALSE(second.sinusoids.empty());  // the sea state brings its slowly varying drift
  EpisodeOptions options;
  options.record_trajectory = true;
  options.sample_interval_s = 1.0;
  const EpisodeResult r = RunEpisode(spec, options);
  ASSERT_TRUE(r.ok()) << ToString(r.status);

  const double t_change = second.start_time_s;
  const double t_final = spec.scenario.t_final_s;
  const Window settled_first = Stats(r.trajectory, t_change - 300, t_change);
  const Window after_change = Stats(r.trajectory, t_change, t_change + 300);
  const Window settled_second = Stats(r.trajectory, t_final - 300, t_final);
  const double offset_first = ProportionalOffset(spec, first.constant);
  const double offset_second = ProportionalOffset(spec, second.constant);
  const double offset_step = ProportionalOffset(spec, second.constant - first.constant);

  EXPECT_LT(settled_first.mean.head<2>().norm(), 0.1 * offset_first);
  EXPECT_GT(after_change.peak_distance, 0.25 * offset_step);
  EXPECT_LT(settled_second.mean.head<2>().norm(), 0.1 * offset_second);
  // Heading: back within 1 mrad on average (the yaw loads are ~10x smaller than the forces).
  EXPECT_LT(std::abs(settled_first.mean.z()), 1e-3);
  EXPECT_LT(std::abs(settled_second.mean.z()), 1e-3);
}

TEST(Section53Test, Scenario1StrongerWindCurrentAndWavesAt1500s) {
  CheckReturnsAfterEachChange("section53-scenario1.textproto");
}

TEST(Section53Test, Scenario2SeaState3Then4At1200s) {
  CheckReturnsAfterEachChange("section53-scenario2.textproto");
}

// ---- Thrusters ---------------------------------------------------------------------------------

EpisodeResult RunRecorded(const EpisodeSpec& spec, double interval = 0.1) {
  EpisodeOptions options;
  options.record_trajectory = true;
  options.sample_interval_s = interval;
  return RunEpisode(spec, options);
}

// The paper episode's commands reach |tau| ~ 0.3-0.4 (kq = 1) in the first seconds; a limit of
// 0.05 binds there.
TEST(ThrusterTest, SaturationIsRespectedAtEveryRecordedStep) {
  EpisodeSpec spec;
  spec.thrusters.max_force = {0.05, 0.05, 0.01};
  const EpisodeResult r = RunRecorded(spec);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.trajectory.tau_commanded.size(), r.trajectory.t.size());
  bool commanded_beyond = false;
  for (size_t i = 0; i < r.trajectory.t.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_LE(std::abs(r.trajectory.tau[i][a]), spec.thrusters.max_force[a] + 1e-12)
          << "t = " << r.trajectory.t[i] << " axis " << a;
      if (std::abs(r.trajectory.tau_commanded[i][a]) > spec.thrusters.max_force[a]) {
        commanded_beyond = true;
        EXPECT_EQ(std::abs(r.trajectory.tau[i][a]), spec.thrusters.max_force[a]);
      }
    }
  }
  EXPECT_TRUE(commanded_beyond);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(r.saturated_time_s[a], 0.0) << a;
    EXPECT_LT(r.saturated_time_s[a], r.t_end) << a;
  }
  EXPECT_EQ(r.rate_limited_time_s, Vec3::Zero());
}

// The saturated time integrated as a state agrees with the recorded trajectory's count of
// saturated samples (0.1 s grid: each switching can be off by one interval; 5 s covers them).
TEST(ThrusterTest, SaturatedTimeMatchesTheTrajectory) {
  EpisodeSpec spec;
  spec.thrusters.max_force = {0.05, 0.05, 0.01};
  const EpisodeResult r = RunRecorded(spec, 0.1);
  for (int a = 0; a < 3; ++a) {
    double counted = 0.0;
    for (size_t i = 0; i < r.trajectory.t.size(); ++i) {
      if (std::abs(r.trajectory.tau_commanded[i][a]) > spec.thrusters.max_force[a]) counted += 0.1;
    }
    EXPECT_NEAR(r.saturated_time_s[a], counted, 5.0) << a;
  }
}

// Limits that never bind change nothing but the state layout: the ISE agrees to the integration
// tolerance (the extra states take part in the step-size control, so the last bits differ).
TEST(ThrusterTest, LimitsThatDoNotBindChangeNothing) {
  const EpisodeResult plain = RunEpisode(EpisodeSpec{});
  EpisodeSpec spec;
  spec.thrusters.max_force = {10.0, 10.0, 10.0};
  const EpisodeResult limited = RunEpisode(spec);
  ASSERT_TRUE(limited.ok());
  EXPECT_EQ(limited.saturated_time_s, Vec3::Zero());
  EXPECT_NEAR(limited.ise, plain.ise, 1e-5 * plain.ise);
  EXPECT_TRUE(RunRecorded(EpisodeSpec{}, 1.0).trajectory.tau_commanded.empty());
}

// A rate limit: between two samples the applied force changes by at most max_rate * interval.
// Tolerance 1 % of that change: tau_applied is an integrated state, and the Dormand-Prince step
// and its dense output are polynomials that cannot follow the kink where the limit starts to bind
// exactly (measured overshoot 0.06 %).
TEST(ThrusterTest, RateLimitIsRespected) {
  EpisodeSpec spec;
  spec.thrusters.max_force = {0.05, 0.05, 0.01};
  spec.thrusters.max_rate = {0.01, 0.01, 0.002};
  const double dt = 0.1;
  const EpisodeResult r = RunRecorded(spec, dt);
  ASSERT_TRUE(r.ok());
  const Trajectory& tr = r.trajectory;
  EXPECT_EQ(tr.tau.front(), Vec3::Zero());  // thrusters start idle
  for (size_t i = 1; i < tr.t.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_LE(std::abs(tr.tau[i][a] - tr.tau[i - 1][a]),
                spec.thrusters.max_rate[a] * dt * 1.01)
          << "t = " << tr.t[i] << " axis " << a;
      ASSERT_LE(std::abs(tr.tau[i][a]), spec.thrusters.max_force[a] + 1e-12);
    }
  }
  for (int a = 0; a < 3; ++a) EXPECT_GT(r.rate_limited_time_s[a], 0.0) << a;
}

// Gains that only work without limits lose. Without limits, K_q = 10 I (the upper bound of the
// paper's search space, where its PSO ends) beats K_q = I by a factor ~5 in ISE. With thrusters
// of 0.05 / 0.05 / 0.01 and rate limits 0.01 / 0.01 / 0.002 per s (5 s from idle to full, a slow
// but ordinary thruster), K_q = 10 I loses to K_q = I: high K_q asks for fast changes of tau, the
// rate limiter lags behind them (its phase lag grows with the amplitude), and the yaw loop - the
// smallest inertia - falls into a limit cycle with the yaw moment banging between its limits.
// Saturation alone (no rate limit) does not do this: there K_q = 10 I still wins, which the test
// pins too so that the comparison says where the loss comes from.
TEST(ThrusterTest, GainsThatOnlyWorkWithoutLimitsLose) {
  auto run = [](double kq, bool limits, bool rate) {
    EpisodeSpec spec;
    spec.controller.gains.kq = {kq, kq, kq};
    if (limits) spec.thrusters.max_force = {0.05, 0.05, 0.01};
    if (rate) spec.thrusters.max_rate = {0.01, 0.01, 0.002};
    return RunRecorded(spec, 1.0);
  };
  const EpisodeResult high_free = run(10.0, false, false);
  const EpisodeResult moderate_free = run(1.0, false, false);
  EXPECT_LT(high_free.ise, 0.5 * moderate_free.ise);

  const EpisodeResult high_saturated = run(10.0, true, false);
  const EpisodeResult moderate_saturated = run(1.0, true, false);
  EXPECT_LT(high_saturated.ise, moderate_saturated.ise);

  const EpisodeResult high = run(10.0, true, true);
  const EpisodeResult moderate = run(1.0, true, true);
  ASSERT_TRUE(high.ok());
  ASSERT_TRUE(moderate.ok());
  EXPECT_GT(high.ise, 1.5 * moderate.ise);
  // The mechanism: a sustained yaw oscillation for K_q = 10 I, none for K_q = I.
  double high_psi = 0.0, moderate_psi = 0.0;
  for (size_t i = 0; i < high.trajectory.t.size(); ++i) {
    if (high.trajectory.t[i] > 1300) high_psi = std::max(high_psi, std::abs(high.trajectory.q[i].z()));
  }
  for (size_t i = 0; i < moderate.trajectory.t.size(); ++i) {
    if (moderate.trajectory.t[i] > 1300) {
      moderate_psi = std::max(moderate_psi, std::abs(moderate.trajectory.q[i].z()));
    }
  }
  EXPECT_GT(high_psi, 0.1);
  EXPECT_LT(moderate_psi, 1e-3);
  EXPECT_GT(high.saturated_time_s.z(), 0.5 * high.t_end);
  EXPECT_LT(moderate.saturated_time_s.z(), 0.1 * moderate.t_end);
}

}  // namespace
}  // namespace dptune::sim
