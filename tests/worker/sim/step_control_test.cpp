// PI step control (integrator { step_control: PI_CONTROL }) against the default I control, on
// the paper's closed loop over gain sets from the box's corners to its middle: each episode's ISE
// error against a far tighter reference, its right-hand sides and its rejected steps.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "config/config_proto.hpp"
#include "worker/sim/episode.hpp"

namespace dptune::sim {
namespace {

EpisodeSpec PaperSpec(const Vec3& kq) {
  auto spec = ToEpisodeSpec(PaperConfig(), "configs/paper.textproto");
  EXPECT_TRUE(spec.ok());
  spec->controller.gains.kq = kq;
  return *spec;
}

// ISE's relative error against the same episode at I control, rtol 1e-10, atol 1e-12 (whose own
// error is ~1e-12 relative: it moves by less than that when tightened further).
double IseError(const EpisodeSpec& spec, const EpisodeResult& result) {
  EpisodeSpec reference = spec;
  reference.integrator.rtol = 1e-10;
  reference.integrator.atol = 1e-12;
  reference.integrator.step_control = StepControl::kIntegral;
  const EpisodeResult r = RunEpisode(reference);
  EXPECT_TRUE(r.ok());
  return std::abs(result.ise - r.ise) / r.ise;
}

// The paper's problem is smooth (no thrusters) and its steps are limited by stability, where the
// I control's steps grow past the bound and are rejected again and again. With PI control, at the
// same tolerances, every gain set below takes fewer right-hand sides and nearly no rejections,
// and lands no farther from the reference. Measured (rhs, rejected, error; I | PI):
//   kq = 1:           6854, 130, 4.0e-9 | 6134, 0, 1.8e-9
//   kq = 10:          5564,  71, 8.1e-8 | 5198, 1, 4.7e-8
//   kq = (0.5, 3, 7): 6350, 111, 3.2e-8 | 5762, 3, 1.7e-8
//   kq = (10, 10, 0.001) and kq = 0.01: 5 % and 9 % fewer rhs, 1 and 2 rejected, error 0.56x
//   and 0.68x.
TEST(StepControlTest, PiControlIsCheaperAndNoLessAccurateOnThePapersProblem) {
  const std::vector<Vec3> gain_sets = {Vec3(1, 1, 1), Vec3(10, 10, 10), Vec3(0.5, 3, 7),
                                       Vec3(10, 10, 0.001), Vec3(0.01, 0.01, 0.01)};
  for (const Vec3& kq : gain_sets) {
    const EpisodeSpec i_spec = PaperSpec(kq);
    EpisodeSpec pi_spec = i_spec;
    pi_spec.integrator.step_control = StepControl::kProportionalIntegral;
    const EpisodeResult i = RunEpisode(i_spec);
    const EpisodeResult pi = RunEpisode(pi_spec);
    ASSERT_TRUE(i.ok() && pi.ok());
    const std::string name = "kq = (" + std::to_string(kq.x()) + ", " + std::to_string(kq.y()) +
                             ", " + std::to_string(kq.z()) + ")";
    EXPECT_LT(pi.rhs_evaluations, i.rhs_evaluations) << name;
    EXPECT_LE(pi.rejected_steps * 20, i.rejected_steps) << name;
    EXPECT_LE(IseError(pi_spec, pi), IseError(i_spec, i)) << name;
  }
}

// The default is the I control: the paper's episode is what it always was (6854 right-hand
// sides, 130 rejected steps: the same steps as SciPy's RK45, tests/peers/scipy_crosscheck.py).
TEST(StepControlTest, TheDefaultIsTheIControl) {
  const EpisodeSpec spec = PaperSpec(Vec3(1, 1, 1));
  EXPECT_EQ(spec.integrator.step_control, StepControl::kIntegral);
  const EpisodeResult r = RunEpisode(spec);
  EXPECT_EQ(r.rhs_evaluations, 6854);
  EXPECT_EQ(r.rejected_steps, 130);
}

}  // namespace
}  // namespace dptune::sim
