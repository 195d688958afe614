#pragma once
/// One closed-loop episode as a pure function: RunEpisode(spec, options) -> result.
/// Same spec gives the same bits. Numerical failure is a status, never an exception.

#include <array>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "worker/sim/closed_loop_lanes.hpp"
#include "worker/sim/constraints.hpp"
#include "worker/sim/controller.hpp"
#include "worker/sim/disturbance.hpp"
#include "worker/sim/types.hpp"
#include "worker/sim/vessel.hpp"

namespace dptune::sim {

/// Dormand-Prince 5(4) (as MATLAB's ode45), classical RK4 with a fixed step, or Hairer's DOP853
/// (order 8, integrators.hpp), adaptive with the same error norm and tolerances.
enum class IntegratorKind { kDormandPrince, kRk4, kDop853 };
const char* ToString(IntegratorKind kind);
/// The kinds with error-controlled steps (Dormand-Prince, DOP853): tolerances, max_step_s and
/// step_control apply to them, and they run in lanes (episode_batch.hpp).
inline bool IsAdaptive(IntegratorKind kind) {
  return kind == IntegratorKind::kDormandPrince || kind == IntegratorKind::kDop853;
}

/// The most steps an episode may be given (integrator.max_steps): at ~1 µs a step, about 100 s
/// of one core. More would let one config keep a machine busy for days.
inline constexpr int64_t kMaxIntegratorSteps = 100'000'000;

/// How Dormand-Prince follows its error estimate (AdaptiveOptions::pi_beta).
enum class StepControl { kIntegral, kProportionalIntegral };
const char* ToString(StepControl control);  ///< "I", "PI"

struct IntegratorParams {
  IntegratorKind kind = IntegratorKind::kDormandPrince;
  StepControl step_control = StepControl::kIntegral;  ///< the adaptive methods only
  double rtol = 1e-6;
  double atol = 1e-9;
  double dt = 0.01;          ///< RK4 step [s]
  double max_step_s = 0.0;   ///< adaptive methods' largest step [s]; 0 = T_f / 10
  int64_t max_steps = 1'000'000;  ///< at most kMaxIntegratorSteps
  double divergence_bound = 1e6;  ///< any |q|, |p| or |z3| above this ends the episode
};

struct ScenarioParams {
  Vec3 initial_q{-10.0, -10.0, 4.0};  ///< earth frame (x [m], y [m], psi [rad])
  Vec3 initial_p = Vec3::Zero();      ///< body-frame momenta p = M nu
  Vec3 initial_z3 = Vec3::Zero();
  Vec3 setpoint = Vec3::Zero();       ///< earth frame (x, y, psi)
  double t_final_s = 1500.0;
};

/// Thruster limits between the controller and the plant, per body axis (surge force, sway force,
/// yaw moment, in the model's units). A zero limit is no limit; no limits at all keeps the plain
/// 13-state episode. Force limits alone are a static clamp of the controller output. A rate limit
/// (or a time constant) adds a first-order actuator: tau_applied is a state with
/// d tau_applied/dt = clamp((sat(tau_cmd) - tau_applied) / time_constant, +-max_rate), starting at
/// 0 (thrusters idle), and the plant gets sat(tau_applied).
struct ThrusterParams {
  Vec3 max_force = Vec3::Zero();  ///< |tau_i| limit; 0 = unlimited
  Vec3 max_rate = Vec3::Zero();   ///< |d tau_i / dt| limit [1/s]; 0 = unlimited
  double time_constant_s = 0.0;   ///< actuator lag; 0 = kDefaultActuatorTimeConstantS if rate limited

  bool HasForceLimit() const { return (max_force.array() > 0.0).any(); }
  bool HasDynamics() const { return time_constant_s > 0.0 || (max_rate.array() > 0.0).any(); }
  bool any() const { return HasForceLimit() || HasDynamics(); }
};
inline constexpr double kDefaultActuatorTimeConstantS = 1.0;

struct CostParams {
  bool wrap_heading = false;  ///< wrap the cost's heading error into [-pi, pi] (the paper does not)
  /// Per-axis weights of the error in ISE, IAE and ITAE (cost.weights); (1, 1, 1) is the paper.
  Vec3 weights = Vec3::Ones();
};

/// How a spec's numbers relate to SI (vessel.units; docs/sea-states.md, "Units"). An episode
/// runs in the model's units either way. An SI config's forces are divided on the way in by one
/// force unit F (its moments by F x 1 m), so that its states are of order one like the paper's and
/// the integrator's absolute tolerance and divergence bound keep their meaning; outputs multiply
/// by F again. The gains stay in the config's units everywhere (ControllerTerms converts them).
struct UnitSystem {
  /// F [N] of an SI config: a power of two, so both conversions are exact. 0 = the paper's scaled
  /// units (forces / (m g), moments / (m g L)), which inputs and outputs keep as they are.
  double force_unit_n = 0.0;

  bool si() const { return force_unit_n > 0.0; }
  /// Model force -> the config's unit: F for SI (N, N m), 1 in scaled units.
  double force_scale() const { return si() ? force_unit_n : 1.0; }
};

/// The SI force unit of a vessel whose SI mass matrix has surge inertia `surge_mass_kg`: the power
/// of two nearest its weight (m_11 g), so that the model's M_11 is about 1/g as in every SI
/// config, whatever the vessel's size.
double SiForceUnit(double surge_mass_kg);

struct EpisodeSpec {
  VesselModel vessel;
  ControllerParams controller;
  Disturbance disturbance;
  ScenarioParams scenario;
  IntegratorParams integrator;
  CostParams cost;
  ThrusterParams thrusters;
  UnitSystem units;
  /// The run's constraints (config `constraint`), measured by candidates (worker/candidate.hpp);
  /// RunEpisode itself ignores them.
  std::vector<Constraint> constraints;
};

enum class EpisodeStatus {
  kOk,
  kDiverged,           ///< a state exceeded IntegratorParams::divergence_bound
  kNonFinite,          ///< NaN or Inf in the state
  kStepSizeUnderflow,  ///< the adaptive step fell below 16 eps |t|
  kTooManySteps,       ///< more than IntegratorParams::max_steps steps
  /// Stopped at EpisodeOptions::cost_bound (exact pruning, docs/pruning.md): the integrals are
  /// those reached there, lower bounds of the full episode's.
  kPruned,
};
const char* ToString(EpisodeStatus status);

/// Samples on a uniform grid (t = i * interval), from the integrator's dense output.
struct Trajectory {
  std::vector<double> t;
  std::vector<Vec3> q, p, tau, z3;  ///< tau = the force applied to the plant
  /// The controller's output before the thruster limits; filled only when limits are configured.
  std::vector<Vec3> tau_commanded;
  /// The disturbance b(t) at each sample (earth frame); filled by outputs (SimulateWithMetrics),
  /// not by RunEpisode.
  std::vector<Vec3> disturbance;
};

/// The trajectory's q1, q2, q3 columns (what the step metrics and the footprint take).
std::array<std::vector<double>, 3> Positions(const Trajectory& trajectory);

/// The most samples a recorded trajectory holds (the paper's 1500 s at 0.01 s is 150,001): a longer
/// episode is recorded on the coarser grid t_final / (kMaxTrajectorySamples - 1), so memory stays
/// bounded (~26 MB) whatever t_final_s a config gives.
inline constexpr int64_t kMaxTrajectorySamples = 200'001;

/// How far past its cost bound a running integral must be before the episode stops: 1e-9 of the
/// bound, 4 orders above the rounding dips measured (docs/pruning.md).
inline constexpr double kPruneMargin = 1e-9;

/// The cost integrals an episode accumulates, in the order of their states (kIse, kIae, kItae,
/// kEffort in types.hpp): ISE, IAE, ITAE and effort.
enum class CostIntegral { kSquaredError, kAbsoluteError, kTimeAbsoluteError, kControlEffort };

struct EpisodeOptions {
  bool record_trajectory = false;
  /// Requested grid; see kMaxTrajectorySamples and SampleInterval().
  double sample_interval_s = 0.01;
  /// The episode stops (kPruned) after the first accepted step at which the running value of
  /// `bound_on` is >= cost_bound (1 + kPruneMargin) (+inf: never). A running integral only grows,
  /// up to rounding far below the margin (docs/pruning.md), so the full episode's value would be
  /// >= cost_bound too.
  double cost_bound = std::numeric_limits<double>::infinity();
  CostIntegral bound_on = CostIntegral::kSquaredError;
};

/// The grid a trajectory of `t_final` is recorded on: `requested`, or coarser so that it has at
/// most kMaxTrajectorySamples samples.
inline double SampleInterval(double requested, double t_final) {
  const double limit = t_final / static_cast<double>(kMaxTrajectorySamples - 1);
  return requested < limit ? limit : requested;
}

struct EpisodeResult {
  EpisodeStatus status = EpisodeStatus::kOk;
  double t_end = 0.0;  ///< time reached (T_f unless the episode failed)
  double ise = 0.0;    ///< int (e_x^2 + e_y^2 + e_psi^2) dt, paper Eq. (22)
  double iae = 0.0;    ///< int (|e_x| + |e_y| + |e_psi|) dt
  double itae = 0.0;   ///< int t (|e_x| + |e_y| + |e_psi|) dt
  double effort = 0.0; ///< int tau^T tau dt (the applied tau; in the config's units: N^2 s for SI)
  /// Per axis, the time the command exceeded the force limit [s] (0 without limits).
  Vec3 saturated_time_s = Vec3::Zero();
  /// Per axis, the time the actuator ran at its rate limit [s] (0 without a rate limit).
  Vec3 rate_limited_time_s = Vec3::Zero();
  int64_t steps = 0;
  int64_t rejected_steps = 0;
  int64_t rhs_evaluations = 0;
  /// Accepted steps that lowered the running value of EpisodeOptions::bound_on, and by how much
  /// in all: the integrands are >= 0, so only rounding does (docs/pruning.md).
  int64_t decreasing_steps = 0;
  double total_decrease = 0.0;
  Trajectory trajectory;

  bool ok() const { return status == EpisodeStatus::kOk; }
  bool pruned() const { return status == EpisodeStatus::kPruned; }
  /// The optimiser's cost: ISE (a lower bound when pruned), or +infinity when the episode failed.
  double cost() const {
    return ok() || pruned() ? ise : std::numeric_limits<double>::infinity();
  }
};

/// The closed loop: plant (4) + controller (10)-(11) + thrusters + cost integrands, as
/// sys(t, x, dxdt). N is the state layout (types.hpp): kStateSize without thruster limits,
/// kSaturatedStateSize with force limits only, kActuatorStateSize with actuator dynamics. The
/// arithmetic is the one-lane form of closed_loop_lanes.hpp's, so that episodes in SIMD lanes
/// (episode_batch.hpp) and alone give the same bits.
class ClosedLoop {
 public:
  ClosedLoop(const EpisodeSpec& spec);
  void SetPhase(const DisturbancePhase* phase) { coefficients_.SetPhase(0, phase); }
  /// N is deduced from dxdt only: the integrators pass x as an Eigen expression.
  template <int N>
  void operator()(double t, const std::type_identity_t<StateOf<N>>& x, StateOf<N>& dxdt) const;
  /// The error the cost integrates: e = q - q*, heading wrapped into [-pi, pi] if configured.
  /// (The control law always sees the unwrapped error: its Psi = 1/2 e^T C e is not periodic.)
  Vec3 CostError(const Vec3& e) const;
  /// The controller's output tau_cmd at state x.
  template <int N>
  Vec3 Control(const StateOf<N>& x) const;
  /// The force the plant gets at state x (tau_cmd through the thruster limits).
  template <int N>
  Vec3 Applied(const StateOf<N>& x) const;
  /// tau clamped to the force limits.
  Vec3 Saturate(const Vec3& tau) const {
    return {lanes::Saturate(tau.x(), max_force_.x()), lanes::Saturate(tau.y(), max_force_.y()),
            lanes::Saturate(tau.z(), max_force_.z())};
  }
  const ControllerTerms& terms() const { return terms_; }
  /// The right-hand side's coefficients (lane 0): what episodes in lanes take per lane.
  const lanes::LoopCoefficients<double>& coefficients() const { return coefficients_; }

 private:
  ControllerTerms terms_;
  Vec3 setpoint_;
  bool wrap_heading_;
  Vec3 max_force_;  ///< +inf where unlimited
  lanes::LoopCoefficients<double> coefficients_;
};

EpisodeResult RunEpisode(const EpisodeSpec& spec, const EpisodeOptions& options = {});

}  // namespace dptune::sim
