// Config parsing and validation: every rule has a test that checks its message.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "config/config.hpp"
#include "config/config_proto.hpp"

namespace dptune {
namespace {

using ::testing::HasSubstr;

std::string EpisodeError(const std::string& text) {
  auto config = ParseConfigText(text, "test.textproto");
  if (!config.ok()) return config.status().message();
  auto spec = ToEpisodeSpec(*config, "test.textproto");
  EXPECT_FALSE(spec.ok()) << "expected a validation error for: " << text;
  if (spec.ok()) return "";
  EXPECT_EQ(spec.status().code(), StatusCode::kInvalidArgument);
  return spec.status().message();
}

// The episode a valid config gives (a test failure where it is not).
sim::EpisodeSpec EpisodeOf(const std::string& text) {
  auto config = ParseConfigText(text, "t.textproto");
  EXPECT_TRUE(config.ok()) << config.status().message();
  if (!config.ok()) return {};
  auto spec = ToEpisodeSpec(*config, "t.textproto");
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  return spec.ok() ? *spec : sim::EpisodeSpec{};
}

std::string SearchError(const std::string& text) {
  auto config = ParseConfigText(text, "test.textproto");
  if (!config.ok()) return config.status().message();
  auto space = ToSearchSpace(*config, "test.textproto");
  EXPECT_FALSE(space.ok()) << text;
  return space.ok() ? "" : space.status().message();
}

TEST(ConfigTest, PaperConfigGivesThePaperSetUp) {
  const pb::RunConfig config = PaperConfig();
  auto spec = ToEpisodeSpec(config, "paper");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  EXPECT_EQ(spec->vessel.mass(1, 2), -0.0744);
  EXPECT_EQ(spec->vessel.damping(2, 2), 0.0308);
  EXPECT_EQ(spec->controller.gains.kp, sim::Vec3(1.5, 1.0, 0.3));
  EXPECT_EQ(spec->controller.gains.ki, sim::Vec3(0.05, 0.03, 0.06));
  EXPECT_EQ(spec->controller.gains.c, sim::Vec3(0.01, 0.01, 0.08));
  EXPECT_EQ(spec->controller.gains.kq, sim::Vec3(1, 1, 1));
  EXPECT_EQ(spec->scenario.initial_q, sim::Vec3(-10, -10, 4));
  EXPECT_EQ(spec->scenario.t_final_s, 1500.0);
  EXPECT_EQ(spec->integrator.rtol, 1e-6);
  EXPECT_EQ(spec->integrator.atol, 1e-9);
  EXPECT_EQ(spec->integrator.step_control, sim::StepControl::kIntegral) << "ode45's, by default";
  auto space = ToSearchSpace(config, "paper");
  ASSERT_TRUE(space.ok());
  ASSERT_EQ(space->size(), 3u);
  EXPECT_EQ((*space)[2].name, "kq3");
  EXPECT_EQ((*space)[2].lower, 0.001);
  EXPECT_EQ((*space)[2].upper, 10.0);
}

TEST(ConfigTest, EmptyConfigKeepsPaperDefaults) {
  auto spec = ToEpisodeSpec(pb::RunConfig(), "empty");
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->vessel.mass(0, 0), 1.1274);
  EXPECT_EQ(spec->controller.kind, sim::ControllerKind::kModified);
}

TEST(ConfigTest, ParseErrorNamesFileLineAndColumn) {
  auto config = ParseConfigText("name: \"x\"\nvessel {\n  mas: [1]\n}\n", "bad.textproto");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(config.status().message(), HasSubstr("bad.textproto:3:"));
  EXPECT_THAT(config.status().message(), HasSubstr("mas"));
}

TEST(ConfigTest, SyntaxError) {
  auto config = ParseConfigText("scenario { t_final_s: }\n", "bad.textproto");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(config.status().message(), HasSubstr("bad.textproto:1:"));
}

TEST(ConfigTest, MissingFile) {
  auto config = LoadConfigFile("/nonexistent/dir/x.textproto");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(config.status().message(), HasSubstr("/nonexistent/dir/x.textproto: cannot open"));
}

// A config file is a small regular file; a directory, a device or a huge file is refused before
// it is read (issue 12: `-c /dev/zero` read for 37 s, `-c DIR` said "no free gains").
TEST(ConfigTest, OnlySmallRegularFilesAreRead) {
  EXPECT_THAT(LoadConfigFile("/tmp").status().message(), HasSubstr("/tmp: is a directory"));
  EXPECT_THAT(LoadConfigFile("/dev/zero").status().message(),
              HasSubstr("/dev/zero: not a regular file"));
  const std::string big = ::testing::TempDir() + "/dptune-big.textproto";
  std::ofstream(big) << std::string(kMaxConfigBytes + 1, ' ');
  EXPECT_THAT(LoadConfigFile(big).status().message(),
              HasSubstr("bytes: a config file may have at most 1048576 bytes"));
  std::filesystem::remove(big);
}

// Every enum of the schema is open in proto3 (a number it does not declare parses), and the text
// parser takes any bytes into a string: one walk over the parsed config refuses both, by field.
TEST(ConfigTest, UndeclaredEnumNumbersAndBadUtf8AreRefusedByField) {
  auto error = [](const std::string& text) {
    auto config = ParseConfigText(text, "e.textproto");
    return config.ok() ? std::string("accepted") : config.status().message();
  };
  EXPECT_EQ(error("controller { kind: 77 }"),
            "e.textproto: controller.kind = 77: not a value of ControllerKind (MODIFIED, ORIGINAL)");
  EXPECT_THAT(error("integrator { kind: 77 }"), HasSubstr("integrator.kind = 77: not a value of"));
  EXPECT_THAT(error("cost { aggregation: 77 }"), HasSubstr("cost.aggregation = 77"));
  EXPECT_THAT(error("cost { objectives: [ISE, 9] }"), HasSubstr("cost.objectives[1] = 9"));
  EXPECT_THAT(error("optimizer { variant: 77 }"), HasSubstr("optimizer.variant = 77"));
  EXPECT_THAT(error("optimizer { initial_velocity: 77 }"),
              HasSubstr("optimizer.initial_velocity = 77"));
  EXPECT_THAT(error("cases { disturbance { phase { sinusoid { axis: 5 } } } }"),
              HasSubstr("cases[0].disturbance.phase[0].sinusoid[0].axis = 5"));
  EXPECT_EQ(error("name: \"ship\xff\""), "e.textproto: name: not valid UTF-8 text");
  EXPECT_THAT(error("search { name: \"kq1\xc0\x80\" }"), HasSubstr("search[0].name: not valid"));
  EXPECT_THAT(error("name: \"\xed\xa0\x80\""), HasSubstr("not valid UTF-8"));  // a surrogate
  EXPECT_EQ(error("name: \"Sj\xc3\xb8 \xe2\x86\x92 \xf0\x9f\x9a\xa2\""), "accepted");
}

TEST(ConfigTest, MassWrongSize) {
  EXPECT_THAT(EpisodeError("vessel { mass: [1, 2, 3] }"),
              HasSubstr("test.textproto: vessel.mass = 3 values: expected 9"));
}

TEST(ConfigTest, MassNotSymmetric) {
  EXPECT_THAT(EpisodeError("vessel { mass: [1, 0.1, 0, 0, 1, 0, 0, 0, 1] }"),
              HasSubstr("vessel.mass: must be symmetric"));
}

TEST(ConfigTest, MassNotPositiveDefinite) {
  EXPECT_THAT(EpisodeError("vessel { mass: [1, 0, 0, 0, -1, 0, 0, 0, 1] }"),
              HasSubstr("vessel.mass: must be positive definite (smallest eigenvalue -1)"));
}

TEST(ConfigTest, MassNotFinite) {
  EXPECT_THAT(EpisodeError("vessel { mass: [1, 0, 0, 0, inf, 0, 0, 0, 1] }"),
              HasSubstr("vessel.mass[4] = inf: must be finite"));
}

TEST(ConfigTest, DampingNegativeDefinite) {
  EXPECT_THAT(EpisodeError("vessel { damping: [-1, 0, 0, 0, 1, 0, 0, 0, 1] }"),
              HasSubstr("vessel.damping: must be positive semi-definite"));
}

TEST(ConfigTest, GainVectorWrongSize) {
  EXPECT_THAT(EpisodeError("controller { gains { kp: [1, 2] } }"),
              HasSubstr("controller.gains.kp = 2 values: expected 3"));
}

TEST(ConfigTest, GainNotPositive) {
  EXPECT_THAT(EpisodeError("controller { gains { ki: [0.1, 0, 0.1] } }"),
              HasSubstr("controller.gains.ki[1] = 0: must be > 0 (the matrix must be positive definite)"));
  EXPECT_THAT(EpisodeError("controller { gains { c: [0.1, 0.1, -2] } }"),
              HasSubstr("controller.gains.c[2] = -2: must be > 0"));
  EXPECT_THAT(EpisodeError("controller { gains { kq: [-1, 1, 1] } }"),
              HasSubstr("controller.gains.kq[0] = -1: must be > 0"));
}

TEST(ConfigTest, OriginalControllerDoesNotNeedKq) {
  auto config = ParseConfigText("controller { kind: ORIGINAL gains { kq: [0, 0, 0] } }", "t");
  ASSERT_TRUE(config.ok());
  EXPECT_TRUE(ToEpisodeSpec(*config, "t").ok());
}

TEST(ConfigTest, InitialStateNotFinite) {
  EXPECT_THAT(EpisodeError("scenario { initial_q: [0, nan, 0] }"),
              HasSubstr("scenario.initial_q[1] = nan: must be finite"));
}

TEST(ConfigTest, FinalTimeNotPositive) {
  EXPECT_THAT(EpisodeError("scenario { t_final_s: 0 }"),
              HasSubstr("scenario.t_final_s = 0: must be > 0"));
  EXPECT_THAT(EpisodeError("scenario { t_final_s: -5 }"),
              HasSubstr("scenario.t_final_s = -5: must be > 0"));
}

TEST(ConfigTest, ToleranceRules) {
  EXPECT_THAT(EpisodeError("integrator { rtol: 0 }"),
              HasSubstr("integrator.rtol = 0: must be > 0 and < 1"));
  EXPECT_THAT(EpisodeError("integrator { rtol: -1e-6 }"),
              HasSubstr("integrator.rtol = -1e-06: must be > 0 and < 1"));
  EXPECT_THAT(EpisodeError("integrator { atol: 0 }"), HasSubstr("integrator.atol = 0: must be > 0"));
}

TEST(ConfigTest, StepRules) {
  EXPECT_THAT(EpisodeError("integrator { kind: RK4 dt: 0 }"),
              HasSubstr("integrator.dt = 0: must be > 0"));
  EXPECT_THAT(EpisodeError("scenario { t_final_s: 10 } integrator { dt: 20 }"),
              HasSubstr("integrator.dt = 20: must not exceed scenario.t_final_s = 10"));
  EXPECT_THAT(EpisodeError("integrator { max_step_size_s: -1 }"),
              HasSubstr("integrator.max_step_size_s = -1: must be > 0"));
  EXPECT_THAT(EpisodeError("integrator { max_steps: 0 }"),
              HasSubstr("integrator.max_steps = 0: must be in 1 .. 100000000"));
  EXPECT_THAT(EpisodeError("integrator { divergence_bound: 0 }"),
              HasSubstr("integrator.divergence_bound = 0: must be > 0"));
  EXPECT_THAT(EpisodeError("integrator { kind: RK4 step_control: PI_CONTROL }"),
              HasSubstr("integrator.step_control = PI_CONTROL: only for the adaptive kinds "
                        "DORMAND_PRINCE and DOP853"));
  EXPECT_THAT(EpisodeError("integrator { step_control: 9 }"),
              HasSubstr("integrator.step_control = 9: not a value of StepControl"));
}

TEST(ConfigTest, StepControlIsReadForDormandPrince) {
  for (const auto& [text, control] :
       {std::pair{"", sim::StepControl::kIntegral},
        std::pair{"integrator { step_control: I_CONTROL }", sim::StepControl::kIntegral},
        std::pair{"integrator { step_control: PI_CONTROL }",
                  sim::StepControl::kProportionalIntegral}}) {
    auto config = ParseConfigText(text, "t.textproto");
    ASSERT_TRUE(config.ok()) << config.status().message();
    auto spec = ToEpisodeSpec(*config, "t.textproto");
    ASSERT_TRUE(spec.ok()) << spec.status().message();
    EXPECT_EQ(spec->integrator.step_control, control) << text;
  }
}

TEST(ConfigTest, IntegratorKindsAreRead) {
  EXPECT_EQ(EpisodeOf("").integrator.kind, sim::IntegratorKind::kDormandPrince);
  EXPECT_EQ(EpisodeOf("integrator { kind: DORMAND_PRINCE }").integrator.kind,
            sim::IntegratorKind::kDormandPrince);
  EXPECT_EQ(EpisodeOf("integrator { kind: RK4 }").integrator.kind, sim::IntegratorKind::kRk4);
  const sim::IntegratorParams dop853 =
      EpisodeOf("integrator { kind: DOP853 rtol: 1e-7 atol: 1e-8 max_step_size_s: 3 }")
          .integrator;
  EXPECT_EQ(dop853.kind, sim::IntegratorKind::kDop853);
  EXPECT_EQ(dop853.rtol, 1e-7);
  EXPECT_EQ(dop853.atol, 1e-8);
  EXPECT_EQ(dop853.max_step_s, 3.0);
  EXPECT_STREQ(sim::ToString(dop853.kind), "dop853");
  EXPECT_EQ(EpisodeOf("integrator { kind: DOP853 step_control: PI_CONTROL }")
                .integrator.step_control,
            sim::StepControl::kProportionalIntegral);
}

TEST(ConfigTest, DisturbancePhaseRules) {
  EXPECT_THAT(EpisodeError("disturbance { phase { start_time_s: 5 } }"),
              HasSubstr("disturbance.phase[0].start_time_s = 5: the first phase must start at 0"));
  EXPECT_THAT(
      EpisodeError("disturbance { phase { start_time_s: 0 } phase { start_time_s: 0 } }"),
      HasSubstr("disturbance.phase[1].start_time_s = 0: must be greater than the previous"));
  EXPECT_THAT(EpisodeError("disturbance { phase { constant: [1, 2] } }"),
              HasSubstr("disturbance.phase[0].constant = 2 values: expected 3"));
}

TEST(ConfigTest, SinusoidRules) {
  EXPECT_THAT(EpisodeError("disturbance { phase { sinusoid { amplitude: 1 } } }"),
              HasSubstr("disturbance.phase[0].sinusoid[0].axis = 0: must be X, Y or PSI"));
  // An enum number outside the enum parses (proto3 enums are open): refused, not used as an
  // index (config_fuzz found it once disturbances were sampled at set-up).
  for (const char* axis : {"77", "-1", "4"}) {
    EXPECT_THAT(EpisodeError(std::string("disturbance { phase { sinusoid { axis: ") + axis +
                             " amplitude: 1 frequency_hz: 0.01 } } }"),
                HasSubstr(std::string("disturbance.phase[0].sinusoid[0].axis = ") + axis +
                          ": not a value of Axis (X, Y, PSI)"));
  }
  EXPECT_THAT(
      EpisodeError("disturbance { phase { sinusoid { axis: X frequency_hz: -1 } } }"),
      HasSubstr("disturbance.phase[0].sinusoid[0].frequency_hz = -1: must be finite and >= 0"));
  EXPECT_THAT(EpisodeError("disturbance { phase { sinusoid { axis: Y amplitude: inf } } }"),
              HasSubstr("sinusoid[0].amplitude = inf: must be finite"));
}

TEST(ConfigTest, SearchSpaceRules) {
  EXPECT_THAT(SearchError("search { name: \"kz1\" lower: 1 upper: 2 }"),
              HasSubstr("search[0].name = \"kz1\": unknown gain"));
  EXPECT_THAT(SearchError("search { name: \"kq1\" lower: 1 upper: 2 } "
                          "search { name: \"kq1\" lower: 1 upper: 2 }"),
              HasSubstr("search[1].name = \"kq1\": listed twice"));
  EXPECT_THAT(SearchError("search { name: \"kp2\" lower: 5 upper: 3 }"),
              HasSubstr("search[0] (kp2).lower = 5: must be < upper = 3"));
  EXPECT_THAT(SearchError("search { name: \"kp2\" lower: 1 upper: inf }"),
              HasSubstr("search[0] (kp2).upper = inf: must be finite"));
  EXPECT_THAT(SearchError("search { name: \"c3\" lower: 0 upper: 1 }"),
              HasSubstr("search[0] (c3).lower = 0: must be > 0 (the controller needs positive-definite gains)"));
  EXPECT_THAT(SearchError("controller { kind: ORIGINAL } search { name: \"kq1\" lower: 1 upper: 2 }"),
              HasSubstr("the original controller has no K_q"));
}

TEST(ConfigTest, GainAssignments) {
  sim::ControllerGains gains;
  ASSERT_TRUE(ApplyGainAssignments("kq1=10,kq2=10,kq3=4.125", gains).ok());
  EXPECT_EQ(gains.kq, sim::Vec3(10, 10, 4.125));
  EXPECT_THAT(ApplyGainAssignments("kq9=1", gains).message(), HasSubstr("\"kq9\": unknown gain"));
  EXPECT_THAT(ApplyGainAssignments("kq1", gains).message(), HasSubstr("expected name=value"));
  EXPECT_THAT(ApplyGainAssignments("kq1=abc", gains).message(),
              HasSubstr("kq1 = \"abc\": not a finite decimal number"));
  EXPECT_THAT(ApplyGainAssignments("kq1=1e999", gains).message(),
              HasSubstr("not a finite decimal number"));
  // Issue 12: hex was read (0x10 = 16) and a repeated name kept the last value.
  EXPECT_THAT(ApplyGainAssignments("kq1=0x10", gains).message(),
              HasSubstr("kq1 = \"0x10\": not a finite decimal number"));
  EXPECT_THAT(ApplyGainAssignments("kq1=1,kq1=2", gains).message(),
              HasSubstr("--gains: kq1 is given twice"));
  EXPECT_THAT(ApplyGainAssignments("kq1=nan", gains).message(), HasSubstr("not a finite"));
  ASSERT_TRUE(ApplyGainAssignments("kp1=+2.5e-1,kp2=-0", gains).ok());
  EXPECT_EQ(gains.kp[0], 0.25);
}

TEST(ConfigTest, HashIsStableAndSensitive) {
  pb::RunConfig a = PaperConfig();
  pb::RunConfig b = PaperConfig();
  EXPECT_EQ(ConfigHash(a), ConfigHash(b));
  b.mutable_scenario()->set_t_final_s(1400);
  EXPECT_NE(ConfigHash(a), ConfigHash(b));
}

// ---- Sea states and thrusters (issue 6) ----

std::string SeaStateError(const std::string& fields) {
  return EpisodeError("disturbance { phase { sea_state { " + fields + " } } }");
}

TEST(ConfigTest, CostWeightsAreThreeNonNegativeNotAllZero) {
  auto weights = [](const std::string& list) {
    auto config = ParseConfigText("cost { weights: [" + list + "] }", "test.textproto");
    EXPECT_TRUE(config.ok()) << config.status().message();
    auto spec = ToEpisodeSpec(*config, "test.textproto");
    return spec.ok() ? std::string("ok ") + std::to_string(spec->cost.weights.z())
                     : spec.status().message();
  };
  EXPECT_EQ(weights("1, 1, 100"), "ok 100.000000");
  EXPECT_THAT(weights("1, 1"), HasSubstr("test.textproto: cost.weights = 2 values: must be 3"));
  EXPECT_THAT(weights("1, -1, 1"), HasSubstr("cost.weights[1] = -1: must be finite and >= 0"));
  EXPECT_THAT(weights("1, 1, inf"), HasSubstr("cost.weights[2] = inf"));
  EXPECT_THAT(weights("0, 0, 0"), HasSubstr("must not all be 0"));
  auto plain = ToEpisodeSpec(*ParseConfigText("", "test.textproto"), "test.textproto");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->cost.weights, sim::Vec3(1, 1, 1));
}

TEST(ConfigTest, SeaStateCodeOutOfRange) {
  EXPECT_THAT(SeaStateError("code: 10"),
              HasSubstr("test.textproto: disturbance.phase[0].sea_state.code = 10: must be in "
                        "0..9 (the sea-state codes of the paper's Table 4)"));
  EXPECT_THAT(SeaStateError("code: -1"), HasSubstr("sea_state.code = -1: must be in 0..9"));
}

TEST(ConfigTest, SeaStateHsNegative) {
  EXPECT_THAT(SeaStateError("code: 3 hs_m: -0.5"),
              HasSubstr("disturbance.phase[0].sea_state.hs_m = -0.5: must be finite and >= 0"));
}

TEST(ConfigTest, SeaStatePeakPeriodNotPositive) {
  EXPECT_THAT(SeaStateError("code: 3 tp_s: 0"),
              HasSubstr("disturbance.phase[0].sea_state.tp_s = 0: must be > 0"));
}

TEST(ConfigTest, SeaStateGammaBelowOne) {
  EXPECT_THAT(SeaStateError("code: 3 gamma: 0.5"),
              HasSubstr("sea_state.gamma = 0.5: must be finite and >= 1 (1 = Pierson-Moskowitz)"));
}

TEST(ConfigTest, SeaStateDirectionNotFinite) {
  EXPECT_THAT(SeaStateError("code: 3 wave_direction_rad: inf"),
              HasSubstr("sea_state.wave_direction_rad = inf: must be finite"));
  // Degrees typed where radians belong are refused, with the radians to write (issue 16).
  EXPECT_THAT(SeaStateError("code: 3 wave_direction_rad: 90"),
              HasSubstr("sea_state.wave_direction_rad = 90: must be in [-2 pi, 2 pi] (radians; "
                        "for 90 degrees write wave_direction_deg: 90, or 1.5708 radians)"));
  EXPECT_THAT(SeaStateError("code: 3 current_direction_rad: -45"),
              HasSubstr("sea_state.current_direction_rad = -45"));
  EXPECT_THAT(SeaStateError("code: 3 wind_direction_rad: 180"), HasSubstr("write wind_direction_deg: 180, or 3.14159 radians"));
  EXPECT_THAT(SeaStateError("code: 3 current_direction_rad: nan"),
              HasSubstr("sea_state.current_direction_rad = nan: must be finite"));
  EXPECT_THAT(SeaStateError("code: 3 wind_direction_rad: -inf"),
              HasSubstr("sea_state.wind_direction_rad = -inf: must be finite"));
}

// Directions in degrees (issue 16): the _deg twin of each direction, converted exactly as
// deg * (pi / 180); not both, and within two turns.
TEST(ConfigTest, SeaStateDirectionsInDegrees) {
  const auto phase = [](const std::string& fields) {
    auto config = ParseConfigText("disturbance { phase { sea_state { code: 4 " + fields + " } } }",
                                  "test.textproto");
    EXPECT_TRUE(config.ok()) << config.status().message();
    auto spec = ToEpisodeSpec(*config, "test.textproto");
    EXPECT_TRUE(spec.ok()) << spec.status().message();
    return spec->disturbance.phases.at(0);
  };
  const double to_rad = std::numbers::pi / 180.0;
  char rad[256];
  std::snprintf(rad, sizeof rad, "wave_direction_rad: %.17g current_speed_mps: 0.5 "
                "current_direction_rad: %.17g wind_direction_rad: %.17g",
                45.0 * to_rad, -120.0 * to_rad, 10.0 * to_rad);
  const auto in_rad = phase(rad);
  const auto in_deg = phase("wave_direction_deg: 45 current_speed_mps: 0.5 "
                            "current_direction_deg: -120 wind_direction_deg: 10");
  EXPECT_EQ(in_rad.constant, in_deg.constant);  // bit for bit: the same radians
  ASSERT_EQ(in_rad.sinusoids.size(), in_deg.sinusoids.size());
  for (size_t i = 0; i < in_rad.sinusoids.size(); ++i) {
    EXPECT_EQ(in_rad.sinusoids[i].amplitude, in_deg.sinusoids[i].amplitude) << i;
  }
  EXPECT_THAT(SeaStateError("code: 3 wave_direction_rad: 1 wave_direction_deg: 57"),
              HasSubstr("sea_state.wave_direction_deg: give wave_direction_rad or "
                        "wave_direction_deg, not both"));
  EXPECT_THAT(SeaStateError("code: 3 wind_direction_rad: 0 wind_direction_deg: 5"),
              HasSubstr("sea_state.wind_direction_deg: give wind_direction_rad or"));
  EXPECT_THAT(SeaStateError("code: 3 current_direction_deg: 1000"),
              HasSubstr("sea_state.current_direction_deg = 1000: must be in [-720, 720] (degrees)"));
  EXPECT_THAT(SeaStateError("code: 3 wave_direction_deg: nan"),
              HasSubstr("sea_state.wave_direction_deg = nan: must be in [-720, 720]"));
}

// vessel.particulars (issue 16): left out, the supply vessel's (the shipped sea-state configs do
// not change); given, the loads follow them as their formulas say.
TEST(ConfigTest, VesselParticularsScaleTheSeaStateLoads) {
  const std::string sea = "disturbance { phase { sea_state { code: 0 current_speed_mps: 1 "
                          "current_direction_rad: 1.5707963267948966 wind_speed_mps: 0 } } }\n";
  const auto load = [&](const std::string& vessel) {
    auto config = ParseConfigText(vessel + sea, "test.textproto");
    EXPECT_TRUE(config.ok()) << config.status().message();
    auto spec = ToEpisodeSpec(*config, "test.textproto");
    EXPECT_TRUE(spec.ok()) << spec.status().message();
    return spec->disturbance.phases.at(0).constant;
  };
  const sim::Vec3 base = load("");
  // The supply vessel's values given explicitly change nothing (its current areas are given too:
  // from length x draught they would be 457.2, not 457).
  EXPECT_EQ(base, load("vessel { particulars { mass_kg: 6e6 length_m: 76.2 "
                       "current_front_area_m2: 110 current_side_area_m2: 457 } }"));
  // A current from the beam: sway force = 1/2 rho V^2 cy A_side, in units of m g. Twice the side
  // area (through the draught: A_side = L T) doubles it; twice the mass halves it.
  const sim::Vec3 deep = load("vessel { particulars { draught_m: 12 } }");
  EXPECT_NEAR(deep.y() / base.y(), 76.2 * 12.0 / 457.0, 1e-12);
  const sim::Vec3 heavy = load("vessel { particulars { mass_kg: 12e6 } }");
  EXPECT_NEAR(heavy.y() / base.y(), 0.5, 1e-12);
  const sim::Vec3 coefficient = load("vessel { particulars { current_coefficients: [0.5, 1.8, 0.05] } }");
  EXPECT_NEAR(coefficient.y() / base.y(), 2.0, 1e-12);
  // Tolerance 1e-12: the ratios of the same formula's floating-point results, a few roundings.

  const auto error = [&](const std::string& particulars) {
    auto config = ParseConfigText("vessel { particulars { " + particulars + " } }\n" + sea,
                                  "test.textproto");
    EXPECT_TRUE(config.ok()) << config.status().message();
    auto spec = ToEpisodeSpec(*config, "test.textproto");
    return spec.ok() ? std::string("ok") : spec.status().message();
  };
  EXPECT_THAT(error("length_m: 0"), HasSubstr("test.textproto: vessel.particulars.length_m = 0: must be > 0"));
  EXPECT_THAT(error("air_density_kg_m3: nan"), HasSubstr("vessel.particulars.air_density_kg_m3 = nan"));
  EXPECT_THAT(error("wind_coefficients: [1, 2]"),
              HasSubstr("vessel.particulars.wind_coefficients = 2 values: expected 3 (surge, sway, yaw)"));
  EXPECT_THAT(error("drift_coefficients: [1, -2, 0]"),
              HasSubstr("vessel.particulars.drift_coefficients[1] = -2: must be finite and >= 0"));
}

// configs/vessels/: each file is a valid config, and the supply vessel's states the values the
// loads assume without particulars: the same loads, bit for bit.
TEST(ConfigTest, TheShippedVesselsLoadAndTheSupplyVesselIsTheDefault) {
  const std::string sea = "\ndisturbance { phase { sea_state { code: 5 wave_direction_rad: 0.5 "
                          "current_speed_mps: 0.7 current_direction_rad: 2 } } }\n";
  const auto phase = [&](const std::string& text) {
    auto config = ParseConfigText(text + sea, "vessel");
    EXPECT_TRUE(config.ok()) << config.status().message();
    auto spec = ToEpisodeSpec(*config, "vessel");
    EXPECT_TRUE(spec.ok()) << spec.status().message();
    return spec->disturbance.phases.at(0);
  };
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(DPTUNE_SOURCE_DIR) + "/configs/vessels")) {
    auto config = LoadConfigFile(entry.path().string());
    ASSERT_TRUE(config.ok()) << config.status().message();
    EXPECT_TRUE(ToEpisodeSpec(*config, entry.path().string()).ok()) << entry.path();
    EXPECT_TRUE(config->vessel().has_particulars()) << entry.path() << ": a vessel states its particulars";
    ++files;
  }
  EXPECT_GE(files, 1);
  std::ifstream in(std::string(DPTUNE_SOURCE_DIR) + "/configs/vessels/supply-vessel.textproto");
  std::stringstream text;
  text << in.rdbuf();
  const auto given = phase(text.str());
  const auto assumed = phase("");
  EXPECT_EQ(given.constant, assumed.constant);
  ASSERT_EQ(given.sinusoids.size(), assumed.sinusoids.size());
  for (size_t i = 0; i < given.sinusoids.size(); ++i) {
    EXPECT_EQ(given.sinusoids[i].amplitude, assumed.sinusoids[i].amplitude) << i;
  }
}

TEST(ConfigTest, OwnMassAndDampingWithSeaStatesButNoParticularsAreWarnedAbout) {
  const std::string own = "vessel { mass: [2, 0, 0, 0, 3, 0, 0, 0, 0.5] }\n";
  const std::string sea = "cases { name: \"sea\" disturbance { phase { sea_state { code: 4 } } } }\n";
  const auto warning = [](const std::string& text) {
    auto config = ParseConfigText(text, "own.textproto");
    EXPECT_TRUE(config.ok()) << config.status().message();
    return ParticularsWarning(*config, "own.textproto");
  };
  EXPECT_THAT(warning(own + sea),
              HasSubstr("own.textproto: vessel.mass/damping are not the paper's supply vessel, "
                        "but its sea-state loads use that vessel's particulars (mass_kg 6e+06, "
                        "length_m 76.2"));
  EXPECT_EQ(warning(own), "");                // no sea state: nothing uses the particulars
  EXPECT_EQ(warning(sea), "");                // the paper's vessel
  EXPECT_EQ(warning("vessel { mass: [2, 0, 0, 0, 3, 0, 0, 0, 0.5] particulars { length_m: 50 } }\n" + sea), "");
  // The shipped configs are quiet.
  for (const char* name : {"sea-states", "section53-scenario1", "section53-scenario2"}) {
    auto config = LoadConfigFile(std::string(DPTUNE_SOURCE_DIR) + "/configs/" + name + ".textproto");
    ASSERT_TRUE(config.ok());
    EXPECT_EQ(ParticularsWarning(*config, name), "") << name;
  }
}

TEST(ConfigTest, SeaStateSpeedsNegative) {
  EXPECT_THAT(SeaStateError("code: 3 current_speed_mps: -1"),
              HasSubstr("sea_state.current_speed_mps = -1: must be finite and >= 0"));
  EXPECT_THAT(SeaStateError("code: 3 wind_speed_mps: -2"),
              HasSubstr("sea_state.wind_speed_mps = -2: must be finite and >= 0"));
}

TEST(ConfigTest, SeaStateComponentsOutOfRange) {
  EXPECT_THAT(SeaStateError("code: 3 components: 5000"),
              HasSubstr("sea_state.components = 5000: must be in 0..1024 (0 = mean loads only)"));
}

TEST(ConfigTest, SeaStateNamesItsPhase) {
  EXPECT_THAT(EpisodeError("disturbance { phase { sea_state { code: 3 } } "
                           "phase { start_time_s: 100 sea_state { code: 12 } } }"),
              HasSubstr("disturbance.phase[1].sea_state.code = 12"));
}

// A valid sea state adds its loads to the phase's own constant and sinusoids.
TEST(ConfigTest, SeaStateExpandsIntoThePhase) {
  auto config = ParseConfigText(
      "disturbance { phase { constant: [0.001, 0, 0] sinusoid { axis: X amplitude: 1e-4 } "
      "sea_state { code: 4 wave_direction_rad: 0.7 current_speed_mps: 0.5 components: 16 } } }",
      "t");
  ASSERT_TRUE(config.ok());
  auto spec = ToEpisodeSpec(*config, "t");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  ASSERT_EQ(spec->disturbance.phases.size(), 1u);
  const sim::DisturbancePhase& phase = spec->disturbance.phases[0];
  EXPECT_EQ(phase.sinusoids.size(), 1u + 3u * 16u);
  EXPECT_EQ(phase.sinusoids[0].amplitude, 1e-4);
  EXPECT_GT(phase.constant.x(), 0.001);  // loads towards 0.7 rad push +x
  EXPECT_GT(phase.constant.y(), 0.0);
}

TEST(ConfigTest, ThrusterLimitsWrongSize) {
  EXPECT_THAT(EpisodeError("thrusters { max_force: [1, 2] }"),
              HasSubstr("test.textproto: thrusters.max_force = 2 values: expected 3 (surge, sway, yaw)"));
}

TEST(ConfigTest, ThrusterLimitsNegativeOrNotFinite) {
  EXPECT_THAT(EpisodeError("thrusters { max_force: [0.1, -0.1, 0.1] }"),
              HasSubstr("thrusters.max_force[1] = -0.1: must be finite and >= 0 "
                        "(0 = unlimited)"));
  EXPECT_THAT(EpisodeError("thrusters { max_rate: [0.1, 0.1, inf] }"),
              HasSubstr("thrusters.max_rate[2] = inf: must be finite and >= 0 (0 = unlimited)"));
}

TEST(ConfigTest, ThrusterTimeConstantNotPositive) {
  EXPECT_THAT(EpisodeError("thrusters { max_rate: [0.1, 0.1, 0.1] time_constant_s: 0 }"),
              HasSubstr("thrusters.time_constant_s = 0: must be > 0"));
}

TEST(ConfigTest, ThrustersConvert) {
  auto config = ParseConfigText("thrusters { max_force: [0.05, 0, 0.01] max_rate: [0.01, 0.01, 0] }",
                                "t");
  ASSERT_TRUE(config.ok());
  auto spec = ToEpisodeSpec(*config, "t");
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(spec->thrusters.max_force, sim::Vec3(0.05, 0, 0.01));
  EXPECT_EQ(spec->thrusters.max_rate, sim::Vec3(0.01, 0.01, 0));
  EXPECT_TRUE(spec->thrusters.HasDynamics());
  EXPECT_EQ(spec->thrusters.time_constant_s, 0.0);  // = kDefaultActuatorTimeConstantS
  auto none = ToEpisodeSpec(pb::RunConfig(), "t");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->thrusters.any());
}

}  // namespace
}  // namespace dptune
