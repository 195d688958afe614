#include "worker/sim/episode.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "worker/sim/episode_batch.hpp"
#include "worker/sim/episode_loop.hpp"
#include "worker/sim/sea_state.hpp"

namespace dptune::sim {

const char* ToString(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kDormandPrince:
      return "dormand_prince";
    case IntegratorKind::kRk4:
      return "rk4";
    case IntegratorKind::kDop853:
      return "dop853";
  }
  return "?";
}

const char* ToString(StepControl control) {
  return control == StepControl::kProportionalIntegral ? "PI" : "I";
}

std::array<std::vector<double>, 3> Positions(const Trajectory& trajectory) {
  std::array<std::vector<double>, 3> q;
  for (int axis = 0; axis < 3; ++axis) {
    q[axis].reserve(trajectory.q.size());
    for (const Vec3& v : trajectory.q) q[axis].push_back(v[axis]);
  }
  return q;
}

double SiForceUnit(double surge_mass_kg) {
  // Precondition: a positive, finite mass (M is positive definite). ilogb/ldexp keep it exact.
  const double weight = surge_mass_kg * kGravity;
  int exponent = std::ilogb(weight);
  if (weight / std::ldexp(1.0, exponent) > std::numbers::sqrt2) ++exponent;
  return std::ldexp(1.0, exponent);
}

const char* ToString(EpisodeStatus status) {
  switch (status) {
    case EpisodeStatus::kOk:
      return "ok";
    case EpisodeStatus::kDiverged:
      return "diverged";
    case EpisodeStatus::kNonFinite:
      return "non_finite";
    case EpisodeStatus::kStepSizeUnderflow:
      return "step_size_underflow";
    case EpisodeStatus::kTooManySteps:
      return "too_many_steps";
    case EpisodeStatus::kPruned:
      return "pruned";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 LimitOrInfinity(const Vec3& limit) {
  return {limit.x() > 0.0 ? limit.x() : kInf, limit.y() > 0.0 ? limit.y() : kInf,
          limit.z() > 0.0 ? limit.z() : kInf};
}

}  // namespace

ClosedLoop::ClosedLoop(const EpisodeSpec& spec)
    : terms_(spec.vessel, spec.controller, spec.units.force_scale()),
      setpoint_(spec.scenario.setpoint),
      wrap_heading_(spec.cost.wrap_heading),
      max_force_(LimitOrInfinity(spec.thrusters.max_force)) {
  coefficients_.SetLane(0, terms_, setpoint_, spec.cost.weights, wrap_heading_);
  coefficients_.SetThrusters(0, max_force_, LimitOrInfinity(spec.thrusters.max_rate),
                             1.0 / (spec.thrusters.time_constant_s > 0.0
                                        ? spec.thrusters.time_constant_s
                                        : kDefaultActuatorTimeConstantS));
}

Vec3 ClosedLoop::CostError(const Vec3& e) const {
  if (!wrap_heading_) return e;
  return {e.x(), e.y(), std::remainder(e.z(), 2.0 * std::numbers::pi)};
}

template void ClosedLoop::operator()<kStateSize>(double, const StateOf<kStateSize>&,
                                                 StateOf<kStateSize>&) const;
template Vec3 ClosedLoop::Control<kStateSize>(const StateOf<kStateSize>&) const;
template Vec3 ClosedLoop::Applied<kStateSize>(const StateOf<kStateSize>&) const;

EpisodeResult RunEpisode(const EpisodeSpec& spec, const EpisodeOptions& options) {
  // An adaptive (Dormand-Prince, DOP853) episode is the one-lane form of RunEpisodes
  // (episode_batch.hpp), so that it gives the same bits alone and in a batch.
  if (IsAdaptive(spec.integrator.kind)) return internal::RunAdaptive(spec, options);
  if (spec.thrusters.any()) return internal::RunWithThrusters(spec, options);
  return internal::RunWithLayout<kStateSize>(spec, options);
}

}  // namespace dptune::sim
