// Episodes in SIMD lanes (worker/sim/episode_batch.hpp): every result of a batch is the bits of
// the same episode run alone, whatever shares its lanes and whatever the width; and the one-lane
// arithmetic agrees with the former Eigen form of the same method within its own error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "config/run_setup.hpp"
#include "worker/sim/episode_batch.hpp"
#include "worker/sim/episode_loop.hpp"

namespace dptune::sim {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameResult(const EpisodeResult& a, const EpisodeResult& b, const std::string& what) {
  EXPECT_EQ(a.status, b.status) << what;
  EXPECT_TRUE(SameBits(a.ise, b.ise)) << what << ": " << a.ise << " vs " << b.ise;
  EXPECT_TRUE(SameBits(a.iae, b.iae)) << what;
  EXPECT_TRUE(SameBits(a.itae, b.itae)) << what;
  EXPECT_TRUE(SameBits(a.effort, b.effort)) << what;
  EXPECT_TRUE(SameBits(a.t_end, b.t_end)) << what;
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(SameBits(a.saturated_time_s[i], b.saturated_time_s[i])) << what;
    EXPECT_TRUE(SameBits(a.rate_limited_time_s[i], b.rate_limited_time_s[i])) << what;
  }
  EXPECT_EQ(a.steps, b.steps) << what;
  EXPECT_EQ(a.rejected_steps, b.rejected_steps) << what;
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations) << what;
  EXPECT_EQ(a.decreasing_steps, b.decreasing_steps) << what;
  EXPECT_TRUE(SameBits(a.total_decrease, b.total_decrease)) << what;
}

EpisodeSpec WithDop853(EpisodeSpec spec) {
  spec.integrator.kind = IntegratorKind::kDop853;
  return spec;
}

// docs/sea-states.md's setting for episodes at sea: integrator { kind: DOP853 atol: 1e-7
// step_control: PI_CONTROL } (rtol stays 1e-6).
EpisodeSpec AtSea(EpisodeSpec spec) {
  spec = WithDop853(spec);
  spec.integrator.atol = 1e-7;
  spec.integrator.step_control = StepControl::kProportionalIntegral;
  return spec;
}

// The paper's Dormand-Prince defaults (rtol 1e-6, atol 1e-9, I control).
EpisodeSpec AtTheDefaults(EpisodeSpec spec) {
  spec.integrator.kind = IntegratorKind::kDormandPrince;
  spec.integrator.rtol = 1e-6;
  spec.integrator.atol = 1e-9;
  spec.integrator.step_control = StepControl::kIntegral;
  return spec;
}

// configs/sea-states.textproto's cases at the Dormand-Prince defaults, whatever integrator the
// config ships (it ships AtSea's), so that these tests keep both methods in view.
std::vector<ScenarioSpec> SeaStateScenarios() {
  auto scoring = LoadScoring(std::string(DPTUNE_SOURCE_DIR) + "/configs/sea-states.textproto");
  EXPECT_TRUE(scoring.ok()) << scoring.status().message();
  if (!scoring.ok()) return {};
  for (ScenarioSpec& s : scoring->scenarios) s.episode = AtTheDefaults(s.episode);
  return scoring->scenarios;
}

// Specs that take every branch of the lanes' loop: gains across the search box, the sea states'
// tables and thruster limits, a step change of b(t), weighted and wrapped costs, PI control, a
// small max_step, divergence, the step limit, actuator dynamics; and RK4, which does not run in
// lanes.
std::vector<EpisodeSpec> MixedSpecs() {
  std::vector<EpisodeSpec> specs;
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> gain(0.001, 10.0);
  for (int i = 0; i < 9; ++i) {
    EpisodeSpec s;
    s.controller.gains.kq = {gain(rng), gain(rng), gain(rng)};
    specs.push_back(s);
  }
  for (const ScenarioSpec& scenario : SeaStateScenarios()) {
    specs.push_back(scenario.episode);
    EpisodeSpec tuned = scenario.episode;
    tuned.controller.gains.kq = {10.0, 10.0, 0.001};
    specs.push_back(tuned);
  }
  EpisodeSpec step;  // a step change of b(t) at 500 s (two phases)
  DisturbancePhase calm, wind;
  wind.start_time_s = 500.0;
  wind.constant = {0.01, -0.02, 0.001};
  step.disturbance.phases = {calm, wind};
  specs.push_back(step);
  EpisodeSpec weighted;
  weighted.cost.weights = {2.0, 0.5, 10.0};
  specs.push_back(weighted);
  EpisodeSpec wrapped;
  wrapped.scenario.initial_q = {-10.0, -10.0, 7.0};
  wrapped.cost.wrap_heading = true;
  specs.push_back(wrapped);
  EpisodeSpec pi;
  pi.integrator.step_control = StepControl::kProportionalIntegral;
  specs.push_back(pi);
  EpisodeSpec short_steps;
  short_steps.integrator.max_step_s = 0.7;
  short_steps.integrator.rtol = 1e-8;
  short_steps.integrator.atol = 1e-11;
  specs.push_back(short_steps);
  EpisodeSpec diverging;
  diverging.controller.gains.kp = {-5.0, -5.0, -5.0};  // negative damping: unstable
  specs.push_back(diverging);
  EpisodeSpec pushed;  // a force the controller cannot hold
  pushed.disturbance.phases.push_back({0.0, Vec3(1e7, 0, 0), {}, nullptr});
  specs.push_back(pushed);
  EpisodeSpec limited;
  limited.integrator.max_steps = 37;
  specs.push_back(limited);
  EpisodeSpec rk4;
  rk4.integrator.kind = IntegratorKind::kRk4;
  rk4.integrator.dt = 0.1;
  specs.push_back(rk4);
  EpisodeSpec thrusters;
  thrusters.thrusters.max_force = {0.05, 0.05, 0.01};
  specs.push_back(thrusters);
  EpisodeSpec actuators;
  actuators.thrusters.max_force = {0.05, 0.05, 0.01};
  actuators.thrusters.max_rate = {0.01, 0.01, 0.002};
  actuators.thrusters.time_constant_s = 2.0;
  specs.push_back(actuators);
  // DOP853: the paper's episode, a step change of b(t), actuator dynamics, divergence, the step
  // limit, PI control; the sea states with the setting docs/sea-states.md gives for them.
  for (EpisodeSpec s : {EpisodeSpec{}, step, actuators, diverging, limited, pi}) {
    s.integrator.kind = IntegratorKind::kDop853;
    specs.push_back(s);
  }
  for (const ScenarioSpec& scenario : SeaStateScenarios()) {
    specs.push_back(AtSea(scenario.episode));
  }
  return specs;
}

TEST(EpisodeBatchTest, EveryLaneGivesTheBitsOfItsEpisodeAloneAtEveryWidth) {
  const std::vector<EpisodeSpec> specs = MixedSpecs();
  ASSERT_GE(specs.size(), 20u);
  // Each spec twice: once unbounded, once with a cost bound half-way to its ISE (pruned).
  std::vector<EpisodeJob> jobs;
  std::vector<EpisodeResult> alone;
  for (const EpisodeSpec& spec : specs) {
    EpisodeJob job{&spec, {}};
    jobs.push_back(job);
    alone.push_back(RunEpisode(spec, job.options));
    job.options.cost_bound = 0.5 * alone.back().ise;
    jobs.push_back(job);
    alone.push_back(RunEpisode(spec, job.options));
  }
  int pruned = 0, diverged = 0, limited = 0;
  for (const EpisodeResult& r : alone) {
    pruned += r.pruned();
    diverged += r.status == EpisodeStatus::kDiverged || r.status == EpisodeStatus::kNonFinite;
    limited += r.status == EpisodeStatus::kTooManySteps;
  }
  EXPECT_GT(pruned, 10);  // the table covers what it means to
  EXPECT_GT(diverged, 0);
  EXPECT_GT(limited, 0);
  int saturated = 0, rate_limited = 0;
  for (const EpisodeResult& r : alone) {
    saturated += r.saturated_time_s.maxCoeff() > 0.0;
    rate_limited += r.rate_limited_time_s.maxCoeff() > 0.0;
  }
  EXPECT_GT(saturated, 2);
  EXPECT_GT(rate_limited, 0);
  // Width 4 twice: its AVX2 form (where the CPU has it: an instruction set, not a tool, so a
  // machine without it tests the baseline forms only) and its baseline one.
  RecordProperty("avx2_form_tested", internal::HasAvx2Lanes() ? "yes" : "no");
  for (const auto& [width, avx2] : {std::pair{1, false}, {2, false}, {4, true}, {4, false},
                                    {8, false}}) {
    const std::vector<EpisodeResult> batch = internal::RunEpisodesInLanes(jobs, width, avx2);
    ASSERT_EQ(batch.size(), jobs.size());
    for (size_t i = 0; i < jobs.size(); ++i) {
      ExpectSameResult(batch[i], alone[i], "width " + std::to_string(width) +
                                               (avx2 ? " (AVX2)" : "") + ", job " +
                                               std::to_string(i));
    }
  }
  // The default width, in another order (other lane neighbours, other refill times).
  std::vector<EpisodeJob> reversed(jobs.rbegin(), jobs.rend());
  const std::vector<EpisodeResult> batch = RunEpisodes(reversed);
  for (size_t i = 0; i < jobs.size(); ++i) {
    ExpectSameResult(batch[jobs.size() - 1 - i], alone[i], "reversed, job " + std::to_string(i));
  }
}

TEST(EpisodeBatchTest, FewerJobsThanLanesAndNoJobs) {
  const EpisodeSpec spec;
  const EpisodeResult alone = RunEpisode(spec);
  const EpisodeJob job{&spec, {}};
  const std::vector<EpisodeResult> one = RunEpisodes({&job, 1});
  ASSERT_EQ(one.size(), 1u);
  ExpectSameResult(one[0], alone, "one job");
  EXPECT_TRUE(RunEpisodes({}).empty());
}

TEST(EpisodeBatchTest, RunsInLanesOnlyWhatItCan) {
  EpisodeSpec spec;
  EXPECT_TRUE(RunsInLanes(spec, {}));
  EpisodeOptions recorded;
  recorded.record_trajectory = true;
  EXPECT_FALSE(RunsInLanes(spec, recorded));
  spec.thrusters.max_force = {1.0, 0.0, 0.0};
  EXPECT_TRUE(RunsInLanes(spec, {}));
  spec.integrator.kind = IntegratorKind::kDop853;
  EXPECT_TRUE(RunsInLanes(spec, {}));
  spec.integrator.kind = IntegratorKind::kRk4;
  EXPECT_FALSE(RunsInLanes(spec, {}));
}

TEST(EpisodeBatchTest, TheRecordedEpisodeIsTheBitsOfTheUnrecordedOne) {
  std::vector<ScenarioSpec> scenarios = SeaStateScenarios();
  for (size_t i = 0, n = scenarios.size(); i < n; ++i) {
    scenarios.push_back(scenarios[i]);
    scenarios.back().name += " (DOP853)";
    scenarios.back().episode = WithDop853(scenarios[i].episode);
  }
  for (const ScenarioSpec& scenario : scenarios) {
    EpisodeOptions recorded;
    recorded.record_trajectory = true;
    recorded.sample_interval_s = 0.5;
    const EpisodeResult with = RunEpisode(scenario.episode, recorded);
    EpisodeResult without = RunEpisode(scenario.episode);
    if (scenario.episode.integrator.kind == IntegratorKind::kDop853) {
      // DOP853's continuous extension takes 3 more right-hand sides on each accepted step with
      // a sample in it (most; not the first, short ones), counted as SciPy counts them.
      const int64_t extra = with.rhs_evaluations - without.rhs_evaluations;
      EXPECT_EQ(extra % 3, 0);
      EXPECT_GT(extra, 3 * without.steps * 9 / 10);
      EXPECT_LE(extra, 3 * without.steps);
      without.rhs_evaluations = with.rhs_evaluations;
    }
    ExpectSameResult(with, without, scenario.name);
    ASSERT_EQ(with.trajectory.t.size(), 3001u) << scenario.name;
    // The last sample is the end state, and tau there is the control law's.
    const Vec3 q_end = with.trajectory.q.back();
    EXPECT_TRUE(std::isfinite(q_end.norm()));
    EXPECT_LT(q_end.head<2>().norm(), 1.0) << scenario.name;  // station keeping holds
  }
}

// The lanes' driver spells out the stages and the error norm where AdaptiveDriver (the former
// episode's, on Eigen vectors) leaves their order to Eigen: the same method, other roundings.
// Those can move a step's accept/reject decision, so the two need not agree in every bit; they
// must agree within the method's own error. Against a reference at rtol 1e-11 / atol 1e-14, the
// lanes' ISE must be as accurate as the Eigen driver's (within 5 % of its error, plus 1e-10 of
// the ISE; that error is 1e-11 to 1e-7 here, 2.5e-5 with actuator dynamics), and the two within
// a tenth of that error of each other. Measured: 1e-16 to 3e-14 apart on smooth episodes,
// 4.7e-7 (2 % of the error) with actuator dynamics, whose clamps make rounding matter more.
TEST(EpisodeBatchTest, AgreesWithTheEigenDriverOfTheSameMethod) {
  int compared = 0;
  double largest = 0.0;  // |lanes - eigen| / |eigen - reference|
  for (const EpisodeSpec& spec : MixedSpecs()) {
    if (!RunsInLanes(spec, {}) || spec.integrator.kind != IntegratorKind::kDormandPrince) continue;
    auto eigen_driver = [](const EpisodeSpec& s) {
      return s.thrusters.any() ? internal::RunWithThrusters(s, {})
                               : internal::RunWithLayout<kStateSize>(s, {});
    };
    const EpisodeResult lanes = RunEpisode(spec);
    const EpisodeResult eigen = eigen_driver(spec);
    ASSERT_EQ(lanes.status, eigen.status);
    if (!lanes.ok()) continue;
    EpisodeSpec tight = spec;
    tight.integrator.rtol = 1e-11;
    tight.integrator.atol = 1e-14;
    tight.integrator.max_steps = 10'000'000;
    const EpisodeResult reference = eigen_driver(tight);
    ASSERT_TRUE(reference.ok());
    ++compared;
    const double eigen_error = std::abs(eigen.ise - reference.ise);
    const double difference = std::abs(lanes.ise - eigen.ise);
    EXPECT_LE(std::abs(lanes.ise - reference.ise), 1.05 * eigen_error + 1e-10 * reference.ise)
        << compared;
    EXPECT_LE(difference, 0.1 * eigen_error + 1e-12 * reference.ise) << compared;
    EXPECT_NEAR(static_cast<double>(lanes.steps), static_cast<double>(eigen.steps), 3.0);
    // The saturated time integrates an indicator: its error is of the switching instants, 0.02 s
    // of 204 s with actuator dynamics (reference 203.607 s, the Eigen driver 203.622 s, the
    // lanes 203.632 s). Within twice that error, 0.05 s.
    EXPECT_NEAR(lanes.saturated_time_s.sum(), eigen.saturated_time_s.sum(), 0.05);
    if (eigen_error > 0.0) largest = std::max(largest, difference / eigen_error);
  }
  EXPECT_GE(compared, 20);  // all but the failing three
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", largest);
  RecordProperty("largest_difference_over_the_method_error", text);
}

// DOP853's continuous extension (7th order) between its steps: a recorded DOP853 episode's
// samples against a Dormand-Prince one at rtol 1e-11 / atol 1e-14, on the paper's episode and
// the sea4 case. A wrong coefficient of the extension would put samples off by a good part of
// a step's motion (0.1-1 m in the first seconds). Measured: 4.7e-5 m on the paper's episode, in
// its first 20 s, where DOP853's steps are long for the transient; SciPy's DOP853 gives the same
// 4.72e-5 m there (its dense output at the same tolerances), against Dormand-Prince's 3e-7 m. So
// the bound, 1e-4 m, is the method's, and a trajectory's samples from DOP853 are coarser than
// from Dormand-Prince (docs/sea-states.md, "DOP853"); the costs are integrated, not sampled.
TEST(EpisodeBatchTest, Dop853SamplesBetweenItsStepsAreAccurate) {
  std::vector<EpisodeSpec> specs = {EpisodeSpec{}};
  for (const ScenarioSpec& scenario : SeaStateScenarios()) {
    if (scenario.name == "sea4") specs.push_back(scenario.episode);
  }
  ASSERT_EQ(specs.size(), 2u);
  EpisodeOptions recorded;
  recorded.record_trajectory = true;
  recorded.sample_interval_s = 0.1;
  for (const EpisodeSpec& base : specs) {
    EpisodeSpec tight = base;
    tight.integrator.rtol = 1e-11;
    tight.integrator.atol = 1e-14;
    tight.integrator.max_steps = 10'000'000;
    const EpisodeResult reference = RunEpisode(tight, recorded);
    const EpisodeResult dop853 = RunEpisode(WithDop853(base), recorded);
    ASSERT_TRUE(reference.ok() && dop853.ok());
    ASSERT_EQ(reference.trajectory.t.size(), dop853.trajectory.t.size());
    double largest = 0.0;
    for (size_t i = 0; i < dop853.trajectory.t.size(); ++i) {
      ASSERT_EQ(reference.trajectory.t[i], dop853.trajectory.t[i]);
      largest = std::max(largest, (reference.trajectory.q[i] - dop853.trajectory.q[i]).norm());
    }
    EXPECT_LT(largest, 1e-4);
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", largest);
    RecordProperty("largest_q_difference_m", text);
  }
}

// Why docs/sea-states.md gives DOP853 with PI control at atol 1e-7 for sea states (AtSea): it is
// at least as accurate as Dormand-Prince at the paper's defaults (rtol 1e-6 / atol 1e-9) on
// configs/sea-states.textproto's cases, at the config's gains, at the corner a tuning ends on
// (K_q = (10, 10, 0.001), the thrusters saturating) and at two gain sets drawn over the box, one
// where Dormand-Prince is least accurate; and it takes fewer right-hand sides at sea.
// Reference: DOP853 at rtol 1e-12 / atol 1e-14. Measured 2026-12-22 on 36 episodes, the three
// cases at 12 gain sets (the config's, the corner and 10 drawn log-uniformly over the box, the
// two here among them): DOP853's ISE error 6e-11 to 1.8e-9, Dormand-Prince's 1.5e-9 to
// 1.5e-7, DOP853 the more accurate in all 36; no margin is asked.
TEST(EpisodeBatchTest, Dop853AtSeaIsAsAccurateAsDormandPrinceAtTheDefaults) {
  int compared = 0;
  for (const ScenarioSpec& scenario : SeaStateScenarios()) {
    for (const Vec3& kq : {Vec3(1.0, 1.0, 1.0), Vec3(10.0, 10.0, 0.001),
                           Vec3(0.003, 8.6015, 0.0042), Vec3(0.0945, 0.0057, 0.1175)}) {
      EpisodeSpec dormand_prince = scenario.episode;
      dormand_prince.controller.gains.kq = kq;
      EpisodeSpec tight = WithDop853(dormand_prince);
      tight.integrator.rtol = 1e-12;
      tight.integrator.atol = 1e-14;
      tight.integrator.max_steps = 10'000'000;
      const EpisodeResult reference = RunEpisode(tight);
      const EpisodeResult a = RunEpisode(dormand_prince);
      const EpisodeResult b = RunEpisode(AtSea(dormand_prince));
      ASSERT_TRUE(reference.ok() && a.ok() && b.ok());
      const std::string what = scenario.name + " at K_q = (" + std::to_string(kq[0]) + ", " +
                               std::to_string(kq[1]) + ", " + std::to_string(kq[2]) + ")";
      EXPECT_LE(std::abs(b.ise - reference.ise), std::abs(a.ise - reference.ise)) << what;
      // Fewer right-hand sides at sea; in calm water it can take more where the thrusters
      // saturate (8294 against 7478 at the corner: the kinks cost a high order more).
      if (scenario.name != "calm") {
        EXPECT_LT(b.rhs_evaluations, a.rhs_evaluations) << what;
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 12);
}

}  // namespace
}  // namespace dptune::sim
