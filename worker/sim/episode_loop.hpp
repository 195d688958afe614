#pragma once
/// INTERNAL to worker/sim: the episode loop's templates, shared by episode.cpp (the plain
/// 13-state layout) and episode_thrusters.cpp (the thruster layouts). The layouts live in
/// separate translation units so that instantiating the longer ones does not change how the
/// compiler optimises the plain episode (measured: +13 % time per paper episode otherwise).

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "worker/sim/episode.hpp"
#include "worker/sim/integrators.hpp"

namespace dptune::sim {

template <int N>
Vec3 ClosedLoop::Control(const StateOf<N>& x) const {
  double s = 0.0, c = 0.0;
  lanes::SinCos(x[kQ + 2], s, c);  // as the right-hand side takes them
  const Vec3 e = x.template segment<3>(kQ) - setpoint_;
  double nu[3];
  lanes::MulMat(coefficients_.mass_inv, x.data() + kP, nu);
  Vec3 tau;
  lanes::ControlLaw(coefficients_, c, s, e.data(), nu, x.data() + kZ3, tau.data());
  return tau;
}

template <int N>
Vec3 ClosedLoop::Applied(const StateOf<N>& x) const {
  if constexpr (N == kStateSize) {
    return Control<N>(x);
  } else if constexpr (N == kSaturatedStateSize) {
    return Saturate(Control<N>(x));
  } else {
    static_assert(N == kActuatorStateSize);
    return Saturate(x.template segment<3>(kTauApplied));
  }
}

template <int N>
void ClosedLoop::operator()(double t, const std::type_identity_t<StateOf<N>>& x,
                            StateOf<N>& dxdt) const {
  lanes::ClosedLoopRhs<N>(coefficients_, t, x.data(), dxdt.data());
}

namespace internal {
// The extra states (saturated times, tau_applied, rate-limited times) start at 0.
template <int N>
StateOf<N> InitialState(const ScenarioParams& s) {
  StateOf<N> x = StateOf<N>::Zero();
  x.template segment<3>(kQ) = s.initial_q;
  x.template segment<3>(kP) = s.initial_p;
  x.template segment<3>(kZ3) = s.initial_z3;
  return x;
}

// Returns kOk while the accepted state is usable.
template <int N>
EpisodeStatus CheckState(const StateOf<N>& x, double bound) {
  if (!x.allFinite()) return EpisodeStatus::kNonFinite;
  if (x.template head<kDynamicSize>().cwiseAbs().maxCoeff() > bound) {
    return EpisodeStatus::kDiverged;
  }
  return EpisodeStatus::kOk;
}

// Emits trajectory samples on the grid t_i = i * interval, for all t_i in (t_prev, t_now]
// (and t_0 = 0 at the start), by the driver's dense output.
template <int N>
class Recorder {
 public:
  Recorder(const ClosedLoop& loop, const EpisodeOptions& options, double t_final, Trajectory* out)
      : loop_(loop),
        interval_(SampleInterval(options.sample_interval_s, t_final)),
        out_(options.record_trajectory ? out : nullptr) {
    if (out_ == nullptr) return;
    const auto n = static_cast<size_t>(std::floor(t_final / interval_ + 1e-9)) + 1;
    out_->t.reserve(n);
    out_->q.reserve(n);
    out_->p.reserve(n);
    out_->tau.reserve(n);
    out_->z3.reserve(n);
    if constexpr (N != kStateSize) out_->tau_commanded.reserve(n);
  }

  template <class Driver>
  void Emit(const Driver& driver) {
    if (out_ == nullptr) return;
    for (;;) {
      const double t = static_cast<double>(next_) * interval_;
      if (t > driver.t() + 1e-9 * interval_) return;
      Add(t, driver.Interpolate(t));
      ++next_;
    }
  }

 private:
  void Add(double t, const StateOf<N>& x) {
    out_->t.push_back(t);
    out_->q.push_back(x.template segment<3>(kQ));
    out_->p.push_back(x.template segment<3>(kP));
    out_->z3.push_back(x.template segment<3>(kZ3));
    out_->tau.push_back(loop_.Applied<N>(x));
    if constexpr (N != kStateSize) out_->tau_commanded.push_back(loop_.Control<N>(x));
  }

  const ClosedLoop& loop_;
  double interval_;
  Trajectory* out_;
  int64_t next_ = 0;
};

template <class Driver>
EpisodeResult Integrate(const EpisodeSpec& spec, const EpisodeOptions& options, Driver& driver) {
  constexpr int N = Driver::Vector::RowsAtCompileTime;
  EpisodeResult result;
  ClosedLoop loop(spec);
  const double t_final = spec.scenario.t_final_s;
  const auto& phases = spec.disturbance.phases;
  Recorder<N> recorder(loop, options, t_final, &result.trajectory);

  StateOf<N> x = InitialState<N>(spec.scenario);
  double t = 0.0;
  static_assert(kIae == kIse + 1 && kItae == kIse + 2 && kEffort == kIse + 3);
  const int bound_state = kIse + static_cast<int>(options.bound_on);
  // The effort state integrates the model's forces; results and bounds are in the config's units
  // (N^2 s for SI: F^2 times it; exactly 1 in scaled units).
  const double effort_scale = spec.units.force_scale() * spec.units.force_scale();
  double bound = options.cost_bound;
  if (options.bound_on == CostIntegral::kControlEffort) bound /= effort_scale;
  // The margin (docs/pruning.md): a running integral may dip by rounding, ~1e-14 of its value.
  bound *= 1.0 + kPruneMargin;
  double running = x[bound_state];
  // Integrate phase by phase so that no step straddles a step change of b(t).
  const size_t segments = std::max<size_t>(1, phases.size());
  for (size_t phase = 0; phase < segments && t < t_final; ++phase) {
    double t_end = t_final;
    if (phase + 1 < phases.size()) t_end = std::min(t_final, phases[phase + 1].start_time_s);
    if (t_end <= t) continue;
    loop.SetPhase(phases.empty() ? nullptr : &phases[phase]);
    driver.Start(loop, t, x);
    if (t == 0.0) recorder.Emit(driver);
    while (driver.t() < t_end) {
      if (driver.accepted_steps() >= spec.integrator.max_steps) {
        result.status = EpisodeStatus::kTooManySteps;
        break;
      }
      if (driver.Step(loop, t_end) != StepOutcome::kAccepted) {
        result.status = EpisodeStatus::kStepSizeUnderflow;
        break;
      }
      result.status = CheckState(driver.x(), spec.integrator.divergence_bound);
      if (result.status != EpisodeStatus::kOk) break;
      recorder.Emit(driver);
      // An accepted step can lower a running integral by rounding (Dormand-Prince weighs one
      // stage negatively); measured, so that tests show it stays far below kPruneMargin.
      if (driver.x()[bound_state] < running) {
        ++result.decreasing_steps;
        result.total_decrease += running - driver.x()[bound_state];
      }
      running = driver.x()[bound_state];
      if (running >= bound) {
        result.status = EpisodeStatus::kPruned;
        break;
      }
    }
    x = driver.x();
    t = driver.t();
    if (result.status != EpisodeStatus::kOk) break;
  }
  result.t_end = t;
  result.ise = x[kIse];
  result.iae = x[kIae];
  result.itae = x[kItae];
  result.effort = x[kEffort] * effort_scale;
  if constexpr (N >= kSaturatedStateSize) result.saturated_time_s = x.template segment<3>(kSaturatedTime);
  if constexpr (N == kActuatorStateSize) {
    result.rate_limited_time_s = x.template segment<3>(kRateLimitedTime);
  }
  result.steps = driver.accepted_steps();
  result.rejected_steps = driver.rejected_steps();
  result.rhs_evaluations = driver.rhs_evaluations();
  return result;
}

template <int N>
EpisodeResult RunWithLayout(const EpisodeSpec& spec, const EpisodeOptions& options) {
  const IntegratorParams& ip = spec.integrator;
  if (ip.kind == IntegratorKind::kRk4) {
    FixedStepDriver<N> driver(ip.dt);
    return Integrate(spec, options, driver);
  }
  AdaptiveOptions adaptive;
  adaptive.rtol = ip.rtol;
  adaptive.atol = ip.atol;
  if (ip.step_control == StepControl::kProportionalIntegral) adaptive.pi_beta = kPiBeta;
  adaptive.max_step = ip.max_step_s > 0.0 ? ip.max_step_s : spec.scenario.t_final_s / 10.0;
  AdaptiveDriver<N> driver(adaptive);
  return Integrate(spec, options, driver);
}

/// The episode with thruster limits (layouts kSaturatedStateSize / kActuatorStateSize), in
/// episode_thrusters.cpp. Precondition: spec.thrusters.any().
EpisodeResult RunWithThrusters(const EpisodeSpec& spec, const EpisodeOptions& options);

}  // namespace internal
}  // namespace dptune::sim
