// vessel { units: SI } (issue 16): the same physical vessel given in the paper's scaled units and in
// SI runs the same physical episode, and an SI config's outputs are in N and N m.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "config/config.hpp"
#include "config/config_proto.hpp"
#include "tests/support/config_text.hpp"
#include "worker/episode_summary.hpp"
#include "worker/sim/sea_state.hpp"

namespace dptune {
namespace {

constexpr double kMass = 6.0e6;
constexpr double kLength = 76.2;
constexpr double kForce = kMass * sim::kGravity;             // scaled force unit m g [N]
constexpr double kMoment = kMass * sim::kGravity * kLength;  // scaled moment unit m g L [N m]
constexpr double kAxisUnit[3] = {kForce, kForce, kMoment};

std::string Num(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// Three values, each scaled value times (or divided by) its axis's unit.
std::string Scaled3(const double (&v)[3], int power) {
  std::string out = "[";
  for (int i = 0; i < 3; ++i) {
    out += Num(v[i] * std::pow(kAxisUnit[i], power)) + (i < 2 ? ", " : "]");
  }
  return out;
}

// A diagonal 3x3 matrix, each row scaled by its axis's unit.
std::string Diagonal(const double (&d)[3], int power) {
  std::string out = "[";
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out += Num(i == j ? d[i] * std::pow(kAxisUnit[i], power) : 0.0) + (i * 3 + j < 8 ? ", " : "]");
    }
  }
  return out;
}

// One vessel, episode and disturbance in the scaled units (power 0) or in SI: forces x unit,
// K_p and C x unit, K_I and K_q / unit. Without sway-yaw coupling the scaled model's rows
// (forces / (m g), the moment / (m g L)) are a consistent scaling of an SI vessel, so both texts
// describe the same physics (with the paper's coupled M they would not: docs/sea-states.md).
std::string VesselText(bool si) {
  const int f = si ? 1 : 0;
  const double mass[3] = {1.1274, 1.8902, 0.1278};
  const double damping[3] = {0.0358, 0.1183, 0.0308};
  const double kq[3] = {1.0, 1.2, 0.8};
  const double kp[3] = {1.5, 1.0, 0.3};
  const double ki[3] = {0.05, 0.03, 0.06};
  const double c[3] = {0.01, 0.012, 0.08};
  const double constant[3] = {1e-3, -2e-3, 1e-4};
  const double max_force[3] = {0.05, 0.05, 0.01};
  const double max_rate[3] = {0.01, 0.01, 0.002};
  const double initial_p[3] = {0.1, -0.05, 0.01};
  return std::string("vessel { ") + (si ? "units: SI " : "") + "mass: " + Diagonal(mass, f) +
         " damping: " + Diagonal(damping, f) + " particulars { mass_kg: " + Num(kMass) +
         " length_m: " + Num(kLength) + " } }\n" +
         "controller { gains { kq: " + Scaled3(kq, -f) + " kp: " + Scaled3(kp, f) +
         " ki: " + Scaled3(ki, -f) + " c: " + Scaled3(c, f) + " } }\n" +
         "scenario { initial_q: [-10, -10, 1] initial_p: " + Scaled3(initial_p, f) +
         " t_final_s: 300 }\n" +
         "disturbance { phase { constant: " + Scaled3(constant, f) +
         " sinusoid { axis: Y amplitude: " + Num(5e-4 * (si ? kForce : 1.0)) +
         " frequency_hz: 0.01 } sea_state { code: 4 wave_direction_deg: 60 current_speed_mps: 0.4 "
         "components: 8 } } }\n" +
         "thrusters { max_force: " + Scaled3(max_force, f) + " max_rate: " + Scaled3(max_rate, f) +
         " }\n" +
         // Tight tolerances: the two runs take different steps (their states differ in scale),
         // so what they share is the solution of the ODE, to the integrator's accuracy.
         "integrator { rtol: 1e-10 atol: 1e-12 }\n";
}

sim::EpisodeSpec Spec(const std::string& text) {
  return testing::SpecFromText(text, "units.textproto");
}

TEST(UnitsTest, TheSamePhysicalVesselInScaledAndSiUnitsRunsTheSameEpisode) {
  const EpisodeSummary scaled = SimulateWithMetrics(Spec(VesselText(false)));
  const EpisodeSummary si = SimulateWithMetrics(Spec(VesselText(true)));
  ASSERT_TRUE(scaled.result.ok());
  ASSERT_TRUE(si.result.ok());
  ASSERT_TRUE(si.spec.units.si());
  ASSERT_FALSE(scaled.spec.units.si());
  const sim::Trajectory& a = scaled.result.trajectory;
  const sim::Trajectory& b = si.result.trajectory;
  ASSERT_EQ(a.t.size(), b.t.size());
  // The thrusters saturate (the limits are part of the physics compared). The time saturated
  // integrates a 0/1 indicator, whose switching instants the integrator places to ~1e-5 s
  // (measured 7.4e-6 s apart in 60 s): 1e-4 s.
  EXPECT_GT(scaled.result.saturated_time_s.x(), 1.0);
  EXPECT_NEAR(si.result.saturated_time_s.x(), scaled.result.saturated_time_s.x(), 1e-4);

  // Positions and heading: 1e-7 m / rad. Both runs solve the ODE to rtol 1e-10; the difference
  // measured is 1.5e-9 (the saturation kinks cost the most accuracy), so 1e-7 is a wide margin,
  // and a unit slip (a factor of L = 76 or g on any axis) moves them by centimetres or more.
  // Forces: the SI run's in N and N m, against the scaled run's times m g and m g L, to 1e-7 of
  // each axis's largest value (measured 0.6e-9 to 2.2e-9).
  double q_error = 0.0;
  double tau_max[3] = {0, 0, 0};
  double tau_error[3] = {0, 0, 0};
  double b_error[3] = {0, 0, 0};
  double b_max[3] = {0, 0, 0};
  for (size_t k = 0; k < a.t.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      q_error = std::max(q_error, std::abs(a.q[k][i] - b.q[k][i]));
      tau_max[i] = std::max(tau_max[i], std::abs(b.tau[k][i]));
      tau_error[i] = std::max(tau_error[i], std::abs(a.tau[k][i] * kAxisUnit[i] - b.tau[k][i]));
      b_max[i] = std::max(b_max[i], std::abs(b.disturbance[k][i]));
      b_error[i] = std::max(b_error[i],
                            std::abs(a.disturbance[k][i] * kAxisUnit[i] - b.disturbance[k][i]));
    }
  }
  EXPECT_LT(q_error, 1e-7);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(tau_max[i], 0.0) << i;
    EXPECT_LT(tau_error[i], 1e-7 * tau_max[i]) << "tau" << i + 1;
    // b(t) does not depend on the integration: the same loads to rounding (1e-12).
    EXPECT_GT(b_max[i], 0.0) << i;
    EXPECT_LT(b_error[i], 1e-12 * b_max[i]) << "b" << i + 1;
  }
  // The cost integrals of errors have no force in them: ISE the same to 1e-8 relative (measured
  // 1.6e-11), IAE to 1e-6 (measured 1.9e-8: |e| has kinks where an error crosses zero).
  EXPECT_NEAR(si.result.ise, scaled.result.ise, 1e-8 * scaled.result.ise);
  EXPECT_NEAR(si.result.iae, scaled.result.iae, 1e-6 * scaled.result.iae);
  // The SI effort is int tau_SI^T tau_SI dt: the scaled run's per-axis forces times their units,
  // integrated on the trajectory's 0.01 s grid by the trapezoid rule (1e-3: the grid's error on
  // forces that change by ~1 % per 0.1 s near the kinks).
  double effort = 0.0;
  for (size_t k = 1; k < a.t.size(); ++k) {
    double f0 = 0.0;
    double f1 = 0.0;
    for (int i = 0; i < 3; ++i) {
      f0 += std::pow(a.tau[k - 1][i] * kAxisUnit[i], 2);
      f1 += std::pow(a.tau[k][i] * kAxisUnit[i], 2);
    }
    effort += 0.5 * (f0 + f1) * (a.t[k] - a.t[k - 1]);
  }
  EXPECT_NEAR(si.result.effort, effort, 1e-3 * effort);
}

TEST(UnitsTest, AnSiConfigsOutputsAreInItsOwnUnitsExactly) {
  const std::string text = VesselText(true);
  auto config = ParseConfigText(text, "units.textproto");
  ASSERT_TRUE(config.ok());
  const sim::EpisodeSpec spec = Spec(text);
  // The model's force unit: the power of two nearest the surge weight m_11 g.
  const double weight = config->vessel().mass(0) * sim::kGravity;
  const double f = spec.units.force_unit_n;
  EXPECT_EQ(f, std::exp2(std::round(std::log2(f))));
  EXPECT_LE(f, weight * std::sqrt(2.0));
  EXPECT_GE(f, weight / std::sqrt(2.0));
  // Into the model's units and back is exact (a power of two).
  EXPECT_EQ(spec.vessel.mass(0, 0) * f, config->vessel().mass(0));
  EXPECT_EQ(spec.thrusters.max_force.z() * f, config->thrusters().max_force(2));

  const EpisodeSummary summary = SimulateWithMetrics(spec);
  const nlohmann::json j = SummaryToJson(summary);
  EXPECT_EQ(j["units"]["system"], "SI");
  EXPECT_EQ(j["units"]["force"], "N");
  EXPECT_EQ(j["units"]["moment"], "N*m");
  EXPECT_EQ(j["units"]["force_unit_n"].get<double>(), f);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(j["thrusters"]["max_force"][i].get<double>(), config->thrusters().max_force(i));
    EXPECT_EQ(j["thrusters"]["max_rate"][i].get<double>(), config->thrusters().max_rate(i));
    // The gains are the config's, in SI, as given.
    EXPECT_EQ(j["gains"]["kp" + std::to_string(i + 1)].get<double>(),
              config->controller().gains().kp(i));
    EXPECT_EQ(j["gains"]["ki" + std::to_string(i + 1)].get<double>(),
              config->controller().gains().ki(i));
  }
  // The trajectory starts at the config's initial momenta, in N s.
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(summary.result.trajectory.p.front()[i], config->scenario().initial_p(i));
  }
  const nlohmann::json u = TrajectoryUnitsJson(spec.units);
  EXPECT_EQ(u["tau1"], "N");
  EXPECT_EQ(u["tau3"], "N*m");
  EXPECT_EQ(u["p1"], "N*s");
  EXPECT_EQ(TrajectoryUnitsJson()["tau1"], "m*g");
  const std::string summary_text = SummaryToText(summary);
  EXPECT_NE(summary_text.find("units       SI"), std::string::npos);
  // A person reads the text: headings in degrees (the final heading, near 0, says " deg").
  EXPECT_NE(summary_text.find(" deg\n"), std::string::npos) << summary_text;

  // The scaled units' outputs are unchanged: no conversion at all.
  const EpisodeSummary scaled = SimulateWithMetrics(Spec(VesselText(false)));
  EXPECT_EQ(SummaryToJson(scaled)["units"]["system"], "scaled");
  EXPECT_EQ(SummaryToJson(scaled)["thrusters"]["max_force"][0].get<double>(), 0.05);
}

// Exact pruning on effort compares the bound in the config's units (N^2 s for SI).
TEST(UnitsTest, AnEffortBoundIsInTheConfigsUnits) {
  sim::EpisodeSpec spec = Spec(VesselText(true));
  spec.integrator.rtol = 1e-6;
  spec.integrator.atol = 1e-9;
  const sim::EpisodeResult full = sim::RunEpisode(spec);
  ASSERT_TRUE(full.ok());
  ASSERT_GT(full.effort, 1e9);  // N^2 s of a 6000 t vessel: far above the model's numbers
  sim::EpisodeOptions options;
  options.bound_on = sim::CostIntegral::kControlEffort;
  options.cost_bound = 0.5 * full.effort;
  const sim::EpisodeResult pruned = sim::RunEpisode(spec, options);
  EXPECT_TRUE(pruned.pruned());
  EXPECT_GE(pruned.effort, 0.5 * full.effort);
  EXPECT_LT(pruned.effort, full.effort);
  EXPECT_LT(pruned.t_end, full.t_end);
  options.cost_bound = 2.0 * full.effort;
  const sim::EpisodeResult kept = sim::RunEpisode(spec, options);
  EXPECT_TRUE(kept.ok());
  EXPECT_EQ(kept.effort, full.effort);
}

TEST(UnitsTest, AnSiConfigGivesItsVesselAndGains) {
  const auto error = [](const std::string& text) {
    return testing::SpecProblem(text, "si.textproto");
  };
  const std::string full = VesselText(true);
  EXPECT_EQ(error(full), "ok");
  EXPECT_EQ(error("vessel { units: SI }"),
            "si.textproto: vessel.mass: vessel.units = SI needs it given (the built-in default "
            "is in the paper's scaled units)");
  std::string no_ki = full;
  const auto at = no_ki.find(" ki: [");
  no_ki.erase(at, no_ki.find(']', at) - at + 1);
  EXPECT_EQ(error(no_ki),
            "si.textproto: controller.gains.ki: vessel.units = SI needs it given (the built-in "
            "default is in the paper's scaled units)");
  EXPECT_EQ(error("vessel { units: SCALED }"), "ok");
  // A surge inertia no vessel has (a mass in grams, or a typo): refused before F leaves the
  // range of doubles.
  const std::string gains = " controller { gains { kq: [1, 1, 1] kp: [1, 1, 1] ki: [1, 1, 1] "
                            "c: [1, 1, 1] } }";
  EXPECT_NE(error("vessel { units: SI mass: [1e300, 0, 0, 0, 1, 0, 0, 0, 1] damping: [1, 0, 0, 0, "
                  "1, 0, 0, 0, 1] }" + gains)
                .find("vessel.mass[0] = 1e+300: must be in [1e-3, 1e13] kg"),
            std::string::npos);
  EXPECT_EQ(error("vessel { units: SI mass: [5e4, 0, 0, 0, 6e4, 0, 0, 0, 1e6] damping: [1, 0, 0, "
                  "0, 1, 0, 0, 0, 1] }" + gains),
            "ok");
}

TEST(UnitsTest, TheSiForceUnitIsThePowerOfTwoNearestTheWeight) {
  EXPECT_EQ(sim::SiForceUnit(1.0 / sim::kGravity), 1.0);
  EXPECT_EQ(sim::SiForceUnit(1.4 / sim::kGravity), 1.0);
  EXPECT_EQ(sim::SiForceUnit(1.5 / sim::kGravity), 2.0);
  EXPECT_EQ(sim::SiForceUnit(6.7646e6), std::exp2(26));  // the supply vessel: 6.6e7 N
  EXPECT_EQ(sim::SiForceUnit(1e-3), std::exp2(-7));
}

}  // namespace
}  // namespace dptune
