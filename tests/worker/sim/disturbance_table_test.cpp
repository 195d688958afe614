// The sampled disturbance (worker/sim/disturbance.hpp, SampledSinusoids): the table agrees with
// the direct sum of sines within its stated bound, its a-priori bound holds, phase boundaries stay
// exact, and a sea-state episode costs the same ISE as with the direct sum.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "config/config.hpp"
#include "config/config_proto.hpp"
#include "worker/sim/episode.hpp"
#include "worker/sim/sea_state.hpp"

namespace dptune::sim {
namespace {

DisturbancePhase SeaStatePhase(int code, uint64_t seed, double start = 0.0) {
  SeaStateParams p;
  p.code = code;
  p.wave_direction_rad = 0.7854;
  p.current_speed_mps = 0.5;
  p.current_direction_rad = 1.0;
  p.seed = seed;
  return ExpandSeaState(p, 0.0, start, 0);
}

// Max over a dense, irregular set of times (not the grid's nodes) of |table - direct| per axis,
// and of |b| (the whole disturbance, constant included).
struct Deviation {
  Vec3 abs_error = Vec3::Zero();
  double max_b = 0.0;
};
Deviation Compare(const DisturbancePhase& phase, double t0, double t1, int samples) {
  Deviation d;
  for (int i = 0; i <= samples; ++i) {
    // A golden-ratio sequence: fills [t0, t1] without lining up with any grid.
    const double frac = std::fmod(0.6180339887498949 * i, 1.0);
    const double t = t0 + (t1 - t0) * (i == samples ? 1.0 : frac);
    const Vec3 direct = Disturbance::EvaluateDirect(phase, t);
    const Vec3 table = Disturbance::Evaluate(phase, t);
    d.abs_error = d.abs_error.cwiseMax((table - direct).cwiseAbs());
    d.max_b = std::max(d.max_b, direct.cwiseAbs().maxCoeff());
  }
  return d;
}

TEST(DisturbanceTableTest, AgreesWithTheDirectSumWithinItsBoundForEverySeaState) {
  // Codes 2..9 (1 needs a grid finer than the table's cap: evaluated directly, tested below).
  for (int code = 2; code <= kMaxSeaStateCode; ++code) {
    Disturbance d;
    d.phases.push_back(SeaStatePhase(code, 7));
    d.Sample(1500.0);
    const DisturbancePhase& phase = d.phases[0];
    ASSERT_NE(phase.sampled, nullptr) << "code " << code;
    const Deviation dev = Compare(phase, 0.0, 1500.0, 50000);
    // The a-priori bound holds (with 1e-15 of the amplitude for rounding).
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_LE(dev.abs_error[axis], phase.sampled->error_bound()[axis] + 1e-15 * dev.max_b)
          << "code " << code << " axis " << axis;
    }
    // The requirement: max |db| / max |b| <= 1e-9.
    EXPECT_LE(dev.abs_error.maxCoeff() / dev.max_b, 1e-9) << "code " << code;
  }
}

TEST(DisturbanceTableTest, AGridBeyondTheCapFallsBackToTheExactSum) {
  Disturbance d;
  d.phases.push_back(SeaStatePhase(1, 7));  // H_s 5 cm: slow-drift frequencies up to ~2.8 rad/s
  d.Sample(15000.0);
  EXPECT_EQ(d.phases[0].sampled, nullptr);
  EXPECT_EQ(Disturbance::Evaluate(d.phases[0], 123.4),
            Disturbance::EvaluateDirect(d.phases[0], 123.4));  // bit for bit
}

TEST(DisturbanceTableTest, EachPhaseHasItsOwnTableEndingAtTheNextStart) {
  Disturbance d;
  d.phases.push_back(SeaStatePhase(3, 1, 0.0));
  d.phases.push_back(SeaStatePhase(5, 2, 1200.0));
  d.Sample(1500.0);
  ASSERT_NE(d.phases[0].sampled, nullptr);
  ASSERT_NE(d.phases[1].sampled, nullptr);
  EXPECT_TRUE(d.phases[0].sampled->Covers(1200.0));
  EXPECT_FALSE(d.phases[0].sampled->Covers(1200.0 + 1e-9));
  EXPECT_FALSE(d.phases[1].sampled->Covers(1200.0 - 1e-9));
  EXPECT_TRUE(d.phases[1].sampled->Covers(1500.0));
  // Beyond the sampled span (e.g. a longer t_final later) each phase is still exact.
  EXPECT_EQ(Disturbance::Evaluate(d.phases[1], 1600.0),
            Disturbance::EvaluateDirect(d.phases[1], 1600.0));
  EXPECT_LE(Compare(d.phases[1], 1200.0, 1500.0, 20000).abs_error.maxCoeff() /
                Compare(d.phases[1], 1200.0, 1500.0, 20000).max_b,
            1e-9);
}

// A config of many long sea-state phases: the tables of all phases together stay within the
// memory and build-time budgets; the phases beyond them are evaluated directly (and exactly).
TEST(DisturbanceTableTest, ManyPhasesStayWithinTheBudgets) {
  Disturbance d;
  for (int i = 0; i < 64; ++i) d.phases.push_back(SeaStatePhase(4, i + 1, 1500.0 * i));
  d.Sample(1500.0 * 64);
  int64_t intervals = 0;
  double work = 0.0;
  int direct = 0;
  for (const DisturbancePhase& phase : d.phases) {
    if (phase.sampled == nullptr) {
      ++direct;
      EXPECT_EQ(Disturbance::Evaluate(phase, phase.start_time_s + 10.0),
                Disturbance::EvaluateDirect(phase, phase.start_time_s + 10.0));
      continue;
    }
    intervals += phase.sampled->intervals();
    work += phase.sampled->work();
  }
  EXPECT_LE(intervals, Disturbance::kMaxSampledIntervals);
  EXPECT_LE(work, SampledSinusoids::kMaxWork);
  EXPECT_GT(direct, 0);
  EXPECT_LT(direct, 64);  // the first phases do get tables
}

TEST(DisturbanceTableTest, PhasesWithoutSinusoidsGetNoTable) {
  Disturbance d;
  DisturbancePhase constant;
  constant.constant = {0.01, 0.02, 0.0};
  d.phases.push_back(constant);
  d.Sample(1500.0);
  EXPECT_EQ(d.phases[0].sampled, nullptr);
  EXPECT_EQ(d.At(10.0), constant.constant);
}

// The shipped sea-state config's cases through ToScenarios (which samples): each episode's ISE
// equals the one with the direct sum to 1e-8 relative (the requirement). Why not tighter:
// the adaptive steps see a b(t) that differs in the 11th digit; should an accept/reject decision
// flip, the step sequence changes and the result moves by the order of the integrator's own error
// (~3e-9 relative, docs/sea-states.md). Measured here: the steps did not change, and ISE agreed
// to 1e-15 relative, effort to 3e-14.
TEST(DisturbanceTableTest, SeaStateEpisodesCostWhatTheDirectSumGives) {
  const std::string path = std::string(DPTUNE_SOURCE_DIR) + "/configs/sea-states.textproto";
  auto config = LoadConfigFile(path);
  ASSERT_TRUE(config.ok()) << config.status().message();
  auto scenarios = ToScenarios(*config, path);
  ASSERT_TRUE(scenarios.ok()) << scenarios.status().message();
  int sampled = 0;
  for (const ScenarioSpec& s : *scenarios) {
    EpisodeSpec direct = s.episode;
    for (DisturbancePhase& phase : direct.disturbance.phases) {
      if (phase.sampled != nullptr) ++sampled;
      phase.sampled = nullptr;
    }
    const EpisodeResult a = RunEpisode(s.episode);
    const EpisodeResult b = RunEpisode(direct);
    ASSERT_TRUE(a.ok() && b.ok()) << s.name;
    EXPECT_NEAR(a.ise, b.ise, 1e-8 * b.ise) << s.name;
    EXPECT_NEAR(a.effort, b.effort, 1e-8 * b.effort) << s.name;
  }
  EXPECT_GE(sampled, 2);  // the sea-state cases do use tables
}

}  // namespace
}  // namespace dptune::sim
