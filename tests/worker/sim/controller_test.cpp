// Physics invariants of the dynamic IDA-PBC (paper Section 3).
#include <random>

#include <gtest/gtest.h>

#include "worker/sim/controller.hpp"
#include "worker/sim/episode.hpp"
#include "worker/sim/integrators.hpp"

namespace dptune::sim {
namespace {

Vec3 RandomVec(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

Vec3 RandomPositive(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return {u(rng), u(rng), u(rng)};
}

// Eq. (10) as printed and the law re-derived from the matching conditions (7)-(9) must agree at
// arbitrary states and gains. Tolerance: both are a few dozen flops on O(1..100) numbers, so they
// agree to ~1e-14 relative; 1e-11 leaves room for cancellation and still catches any wrong term
// (each term is at least ~1e-3 of the total for these ranges).
// Every output (metrics.json's controller and controller_note, the text summary, the report) names
// a controller through these: the word round-trips, the original is always a reconstruction.
TEST(ControllerTest, NamesAreOneFunctionsAndRoundTrip) {
  for (ControllerKind kind : {ControllerKind::kModified, ControllerKind::kOriginal}) {
    EXPECT_EQ(ControllerKindNamed(ToString(kind)), kind);
  }
  EXPECT_EQ(ControllerKindNamed("Modified"), std::nullopt);
  EXPECT_EQ(ControllerKindNamed(""), std::nullopt);
  EXPECT_EQ(ControllerTitle(ControllerKind::kModified), "modified (dynamic IDA-PBC)");
  EXPECT_EQ(ControllerTitle(ControllerKind::kOriginal), "original (reconstruction)");
  EXPECT_EQ(ControllerTitle(ControllerKind::kModified, true),
            "modified (dynamic IDA-PBC, paper Eq. 10)");
  EXPECT_EQ(ControllerTitle(ControllerKind::kOriginal, true),
            "original (reconstruction of ref. [27], see docs/controllers.md)");
}

TEST(ControllerTest, Eq10EqualsLawDerivedFromMatching) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    ControllerParams params;
    params.gains.kq = RandomPositive(rng, 0.001, 10);
    params.gains.kp = RandomPositive(rng, 0.01, 5);
    params.gains.ki = RandomPositive(rng, 0.001, 1);
    params.gains.c = RandomPositive(rng, 0.001, 1);
    params.disturbance_estimate = RandomVec(rng, 0.1);
    const ControllerTerms terms(VesselModel{}, params);
    const Vec3 e = RandomVec(rng, 20);
    const Vec3 p = RandomVec(rng, 5);
    const Vec3 z3 = RandomVec(rng, 50);
    const Rotation rot(e.z() + 0.3);
    const Vec3 a = ControlLawEq10(terms, rot, e, p, z3);
    const Vec3 b = ControlLawFromMatching(terms, rot, e, p, z3);
    EXPECT_LE((a - b).norm(), 1e-11 * std::max(1.0, a.norm())) << "trial " << trial;
  }
}

// The rotation term of Eq. (10) matters: flipping its sign (the sign printed in Eq. (17)) breaks
// the match, so the test above can tell the two readings apart.
TEST(ControllerTest, RotationTermSignIsObservable) {
  ControllerParams params;
  const ControllerTerms terms(VesselModel{}, params);
  const Vec3 e(3, -2, 1), p(0.5, 0.4, 0.3), z3(1, 2, 3);
  const Rotation rot(1.0);
  const Vec3 nu = terms.mass_inv * p;
  const Vec3 rotation_term =
      terms.mass * (nu.z() * ApplySkew(rot.ApplyTranspose(terms.kq.cwiseProduct(terms.c.cwiseProduct(e)))));
  EXPECT_GT(rotation_term.norm(), 1e-4);
  const Vec3 flipped = ControlLawEq10(terms, rot, e, p, z3) - 2.0 * rotation_term;
  EXPECT_GT((flipped - ControlLawFromMatching(terms, rot, e, p, z3)).norm(), 1e-4);
}

// With b = 0 the desired energy Hd (8) is a Lyapunov function: dHd/dt = -grad Psi^T K_q grad Psi
// - z2^T M^-1 K_p M^-1 z2 <= 0 (Eq. 12, with the C the paper's Eq. 14 drops). Checked on the
// recorded 0.01 s trajectory: Hd may only rise by the integration error (rtol 1e-10 here, so
// 1e-9 relative to Hd(0) is generous).
TEST(ControllerTest, DesiredEnergyNeverIncreasesWithoutDisturbance) {
  for (ControllerKind kind : {ControllerKind::kModified, ControllerKind::kOriginal}) {
    EpisodeSpec spec;
    spec.controller.kind = kind;
    spec.integrator.rtol = 1e-10;
    spec.integrator.atol = 1e-12;
    EpisodeOptions options;
    options.record_trajectory = true;
    options.sample_interval_s = 0.5;
    const EpisodeResult r = RunEpisode(spec, options);
    ASSERT_TRUE(r.ok());
    const ControllerTerms terms(spec.vessel, spec.controller);
    double previous = std::numeric_limits<double>::infinity();
    double first = 0.0;
    for (size_t i = 0; i < r.trajectory.t.size(); ++i) {
      const Vec3 e = r.trajectory.q[i] - spec.scenario.setpoint;
      const Rotation rot(r.trajectory.q[i].z());
      const Vec3 z2 = Z2(terms, rot, e, r.trajectory.p[i], r.trajectory.z3[i]);
      const double hd = DesiredEnergy(terms, e, z2, r.trajectory.z3[i]);
      if (i == 0) first = hd;
      EXPECT_LE(hd, previous + 1e-9 * first) << ToString(kind) << " t=" << r.trajectory.t[i];
      previous = hd;
    }
    EXPECT_LT(previous, 1e-2 * first) << "the energy must actually decay";
  }
}

// Plant (4) + Eq. (10) is the target closed loop (9): integrate (9) directly in z coordinates
// and compare q(t) = z1(t) + q*. Both runs use rtol 1e-11, so they agree to ~1e-7 m; a wrong term
// in the law gives differences of order 0.1-1 m.
TEST(ControllerTest, MatchedPlantEqualsTargetDynamics) {
  EpisodeSpec spec;
  spec.controller.gains.kq = {3.0, 0.5, 2.0};
  spec.scenario.setpoint = {1.0, -2.0, 0.5};
  spec.scenario.initial_p = {0.2, -0.1, 0.05};
  spec.scenario.initial_z3 = {1.0, 2.0, -1.0};
  spec.scenario.t_final_s = 300;
  spec.integrator.rtol = 1e-11;
  spec.integrator.atol = 1e-12;
  EpisodeOptions options;
  options.record_trajectory = true;
  options.sample_interval_s = 1.0;
  const EpisodeResult plant = RunEpisode(spec, options);
  ASSERT_TRUE(plant.ok());

  const ControllerTerms terms(spec.vessel, spec.controller);
  const Vec3 qs = spec.scenario.setpoint;
  using Z = Eigen::Matrix<double, 9, 1>;
  auto target = [&](double, const Z& z, Z& dz) {
    dz = TargetDynamics(terms, qs.z() + z[2], z.head<3>(), z.segment<3>(3), z.tail<3>());
  };
  Z z0;
  const Vec3 e0 = spec.scenario.initial_q - qs;
  z0 << e0, Z2(terms, Rotation(spec.scenario.initial_q.z()), e0, spec.scenario.initial_p,
               spec.scenario.initial_z3),
      spec.scenario.initial_z3;
  AdaptiveOptions adaptive;
  adaptive.rtol = 1e-11;
  adaptive.atol = 1e-12;
  AdaptiveDriver<9> driver(adaptive);
  driver.Start(target, 0.0, z0);
  double worst = 0.0;
  for (size_t i = 1; i < plant.trajectory.t.size(); ++i) {
    const double t = plant.trajectory.t[i];
    while (driver.t() < t) ASSERT_EQ(driver.Step(target, t), StepOutcome::kAccepted);
    const Vec3 q = driver.x().head<3>() + qs;
    worst = std::max(worst, (q - plant.trajectory.q[i]).cwiseAbs().maxCoeff());
    EXPECT_NEAR(driver.x()[6], plant.trajectory.z3[i].x(), 1e-6);
  }
  EXPECT_LT(worst, 1e-6);
}

// A constant earth-frame disturbance: the integral action drives the error to zero.
TEST(ControllerTest, IntegralActionRejectsConstantDisturbance) {
  EpisodeSpec spec;
  spec.scenario.initial_q = {0, 0, 0};
  spec.scenario.t_final_s = 6000;
  spec.disturbance.phases.push_back({0.0, Vec3(0.002, -0.001, 0.0005), {}, nullptr});
  EpisodeOptions options;
  options.record_trajectory = true;
  options.sample_interval_s = 10;
  const EpisodeResult r = RunEpisode(spec, options);
  ASSERT_TRUE(r.ok());
  const Vec3 final_q = r.trajectory.q.back();
  // The disturbance first pushes the ship by ~0.1 m; after 6000 s (>> the slowest closed-loop
  // time constant, ~600 s here) less than 1 mm / 1 mrad may remain.
  double peak = 0.0;
  for (const Vec3& q : r.trajectory.q) peak = std::max(peak, q.head<2>().norm());
  EXPECT_GT(peak, 0.02);
  EXPECT_LT(final_q.cwiseAbs().maxCoeff(), 1e-3);
}

// The same law without integral action (K_I = 0) keeps the offset computed by hand: at the
// equilibrium p = 0, psi = 0 the plant gives tau = -b, and Eq. (10) gives
// tau = -(I + K_p K_q) C e, so e_i = b_i / (c_i (1 + kp_i kq_i)).
TEST(ControllerTest, WithoutIntegralActionAnOffsetRemains) {
  EpisodeSpec spec;
  spec.controller.gains.ki = Vec3::Zero();
  spec.scenario.initial_q = {0, 0, 0};
  spec.scenario.t_final_s = 4000;
  const Vec3 b(0.002, -0.001, 0.0);
  spec.disturbance.phases.push_back({0.0, b, {}, nullptr});
  EpisodeOptions options;
  options.record_trajectory = true;
  options.sample_interval_s = 10;
  const EpisodeResult r = RunEpisode(spec, options);
  ASSERT_TRUE(r.ok());
  const ControllerGains& g = spec.controller.gains;
  const Vec3 expected(b.x() / (g.c.x() * (1 + g.kp.x() * g.kq.x())),
                      b.y() / (g.c.y() * (1 + g.kp.y() * g.kq.y())), 0.0);
  // expected = (0.08, -0.05, 0) m; after 4000 s the transient is below 1e-5 m.
  EXPECT_NEAR(r.trajectory.q.back().x(), expected.x(), 1e-5);
  EXPECT_NEAR(r.trajectory.q.back().y(), expected.y(), 1e-5);
  EXPECT_NEAR(r.trajectory.q.back().z(), 0.0, 1e-6);
}

}  // namespace
}  // namespace dptune::sim
