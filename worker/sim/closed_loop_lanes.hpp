#pragma once
/// INTERNAL to worker/sim: the closed loop (plant (4), controller (10)-(11), thruster limits,
/// cost integrands) on each state layout of types.hpp, written once over lanes::Lanes<W>: W = 1
/// is ClosedLoop (RunEpisode), W > 1 runs W episodes at once, each lane with its own gains,
/// vessel, scenario, thrusters and disturbance, and the same bits in each lane as on its own
/// (lanes.hpp says why). The arithmetic is spelt out, not left to Eigen's expression templates,
/// so that every width sums in the same order.

#include <cmath>
#include <numbers>

#include "worker/sim/controller.hpp"
#include "worker/sim/disturbance.hpp"
#include "worker/sim/lanes.hpp"
#include "worker/sim/types.hpp"

namespace dptune::sim::lanes {

/// What the closed loop's right-hand side reads, per lane.
template <class T>
struct LoopCoefficients {
  T mass[9]{}, mass_inv[9]{}, damping[9]{};  // row-major
  T kq[3]{}, kp[3]{}, ki[3]{}, c[3]{}, b_hat[3]{};
  T setpoint[3]{};
  T weights[3]{};  // the cost's per-axis weights; 1 is exact, so the paper's sums are unchanged
  // Thruster limits (+inf where unlimited) and the actuator's 1 / time constant.
  T max_force[3]{}, max_rate[3]{};
  T inverse_time_constant{};
  bool wrap_heading[kWidth<T>];
  bool any_wrap = false;
  const DisturbancePhase* phase[kWidth<T>];
  bool any_phase = false;
  // The phases' tables (SampledSinusoids), laid out for AddDisturbance's look-up in the lanes:
  // where a lane has a phase with a table, its span, grid and constant; elsewhere zeros.
  bool all_tabled = false;  // every lane with a phase has a table
  Mask<T> phase_mask{};     // the lanes with a phase (W > 1)
  T table_t0{}, table_t1{}, table_inverse_step{}, phase_constant[3]{};
  const SampledSinusoids* table[kWidth<T>];

  /// Lane `lane` from one episode's terms (SetPhase separately).
  void SetLane(int lane, const ControllerTerms& terms, const Vec3& setpoint_q,
               const Vec3& cost_weights, bool wrap) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        Set(mass[3 * i + j], lane, terms.mass(i, j));
        Set(mass_inv[3 * i + j], lane, terms.mass_inv(i, j));
        Set(damping[3 * i + j], lane, terms.damping(i, j));
      }
      Set(kq[i], lane, terms.kq[i]);
      Set(kp[i], lane, terms.kp[i]);
      Set(ki[i], lane, terms.ki[i]);
      Set(c[i], lane, terms.c[i]);
      Set(b_hat[i], lane, terms.b_hat[i]);
      Set(setpoint[i], lane, setpoint_q[i]);
      Set(weights[i], lane, cost_weights[i]);
    }
    wrap_heading[lane] = wrap;
    any_wrap = false;
    for (bool w : wrap_heading) any_wrap = any_wrap || w;
  }

  /// Lane `lane` from a one-lane set (its phase separately).
  void SetLane(int lane, const LoopCoefficients<double>& one) {
    for (int i = 0; i < 9; ++i) {
      Set(mass[i], lane, one.mass[i]);
      Set(mass_inv[i], lane, one.mass_inv[i]);
      Set(damping[i], lane, one.damping[i]);
    }
    for (int i = 0; i < 3; ++i) {
      Set(kq[i], lane, one.kq[i]);
      Set(kp[i], lane, one.kp[i]);
      Set(ki[i], lane, one.ki[i]);
      Set(c[i], lane, one.c[i]);
      Set(b_hat[i], lane, one.b_hat[i]);
      Set(setpoint[i], lane, one.setpoint[i]);
      Set(weights[i], lane, one.weights[i]);
      Set(max_force[i], lane, one.max_force[i]);
      Set(max_rate[i], lane, one.max_rate[i]);
    }
    Set(inverse_time_constant, lane, one.inverse_time_constant);
    wrap_heading[lane] = one.wrap_heading[0];
    any_wrap = false;
    for (bool w : wrap_heading) any_wrap = any_wrap || w;
  }

  void SetThrusters(int lane, const Vec3& force_limit, const Vec3& rate_limit,
                    double inverse_tau) {
    for (int i = 0; i < 3; ++i) {
      Set(max_force[i], lane, force_limit[i]);
      Set(max_rate[i], lane, rate_limit[i]);
    }
    Set(inverse_time_constant, lane, inverse_tau);
  }

  void SetPhase(int lane, const DisturbancePhase* p) {
    phase[lane] = p;
    table[lane] = p != nullptr ? p->sampled.get() : nullptr;
    const SampledSinusoids* sampled = table[lane];
    Set(table_t0, lane, sampled != nullptr ? sampled->t0() : 0.0);
    Set(table_t1, lane, sampled != nullptr ? sampled->t1() : 0.0);
    Set(table_inverse_step, lane, sampled != nullptr ? sampled->inverse_step() : 0.0);
    for (int i = 0; i < 3; ++i) Set(phase_constant[i], lane, p != nullptr ? p->constant[i] : 0.0);
    if constexpr (kWidth<T> > 1) phase_mask[lane] = p != nullptr ? -1 : 0;
    any_phase = false;
    all_tabled = true;
    for (int l = 0; l < kWidth<T>; ++l) {
      any_phase = any_phase || phase[l] != nullptr;
      all_tabled = all_tabled && (phase[l] == nullptr || table[l] != nullptr);
    }
  }

  LoopCoefficients() {
    for (int l = 0; l < kWidth<T>; ++l) {
      wrap_heading[l] = false;
      phase[l] = nullptr;
      table[l] = nullptr;
    }
  }
};

/// p_dot += T(psi)^T b(t) on the lanes with a disturbance phase (Disturbance::Evaluate's b, the
/// earth-frame load turned into the body frame). Where every such lane's table covers its t, the
/// tables' cubics are evaluated in the lanes (SampledSinusoids::At's arithmetic, operation for
/// operation); otherwise lane by lane. The same bits either way.
template <class T>
DPTUNE_LANES_INLINE void AddDisturbance(const LoopCoefficients<T>& k, const T& t, const T& c,
                                        const T& s, T* p_dot) {
  constexpr int W = kWidth<T>;
  if constexpr (W > 1) {
    // Every lane with a phase has a table that covers its t (SampledSinusoids::Covers).
    const Mask<T> covered = (t >= k.table_t0) & (t <= k.table_t1);
    bool tabled = k.all_tabled;
    for (int l = 0; l < W; ++l) tabled = tabled && (covered[l] != 0 || k.phase[l] == nullptr);
    if (tabled) {
      // SampledSinusoids::At, lane by lane where it indexes, in the lanes where it computes.
      // Lanes without a phase read zeros and are masked out.
      static constexpr double kZeros[12] = {};
      const T u = (t - k.table_t0) * k.table_inverse_step;
      T fraction{};
      const double* a[W];
      for (int l = 0; l < W; ++l) {
        a[l] = kZeros;
        if (k.table[l] == nullptr) continue;
        double fl;
        a[l] = k.table[l]->Node(u[l], fl);
        fraction[l] = fl;
      }
      T node[12];
      for (int j = 0; j < 12; ++j) {
        if constexpr (W == 2) {
          node[j] = T{a[0][j], a[1][j]};
        } else if constexpr (W == 4) {
          node[j] = T{a[0][j], a[1][j], a[2][j], a[3][j]};
        } else {
          for (int l = 0; l < W; ++l) node[j][l] = a[l][j];
        }
      }
      const T f2 = fraction * fraction, r = 1.0 - fraction;
      const T r2 = r * r;
      const T h00 = (1.0 + 2.0 * fraction) * r2, h10 = fraction * r2,
              h01 = f2 * (3.0 - 2.0 * fraction), h11 = -f2 * r;
      T b[3];
      for (int i = 0; i < 3; ++i) {
        b[i] = k.phase_constant[i] +
               (h00 * node[i] + h10 * node[3 + i] + h01 * node[6 + i] + h11 * node[9 + i]);
      }
      const Mask<T>& mask = k.phase_mask;
      p_dot[0] = Blend(mask, T(p_dot[0] + (c * b[0] + s * b[1])), p_dot[0]);
      p_dot[1] = Blend(mask, T(p_dot[1] + (-s * b[0] + c * b[1])), p_dot[1]);
      p_dot[2] = Blend(mask, T(p_dot[2] + b[2]), p_dot[2]);
      return;
    }
  }
  for (int l = 0; l < W; ++l) {
    if (k.phase[l] == nullptr) continue;
    const Vec3 b = Disturbance::Evaluate(*k.phase[l], Get(t, l));
    const double cl = Get(c, l), sl = Get(s, l);
    Set(p_dot[0], l, Get(p_dot[0], l) + (cl * b.x() + sl * b.y()));
    Set(p_dot[1], l, Get(p_dot[1], l) + (-sl * b.x() + cl * b.y()));
    Set(p_dot[2], l, Get(p_dot[2], l) + b.z());
  }
}

/// m v for a row-major 3x3 m.
template <class T>
DPTUNE_LANES_INLINE void MulMat(const T* m, const T* v, T* out) {
  for (int i = 0; i < 3; ++i) out[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
}

/// T(psi) v (body -> earth).
template <class T>
DPTUNE_LANES_INLINE void Rotate(const T& c, const T& s, const T* v, T* out) {
  const T x = c * v[0] - s * v[1], y = s * v[0] + c * v[1];
  out[0] = x;
  out[1] = y;
  out[2] = v[2];
}

/// T(psi)^T v (earth -> body).
template <class T>
DPTUNE_LANES_INLINE void RotateBack(const T& c, const T& s, const T* v, T* out) {
  const T x = c * v[0] + s * v[1], y = -s * v[0] + c * v[1];
  out[0] = x;
  out[1] = y;
  out[2] = v[2];
}

/// Paper Eq. (10) as printed (ControlLawEq10 in controller.hpp; docs/controllers.md), given
/// nu = M^-1 p: tau from e = q - q*, cos/sin of psi and z3.
template <class T>
DPTUNE_LANES_INLINE void ControlLaw(const LoopCoefficients<T>& k, const T& c, const T& s,
                                    const T* e, const T* nu, const T* z3, T* tau) {
  const T r = nu[2];  // yaw rate: T_dot = r dT/dpsi
  T grad[3], kq_grad[3], tt_grad[3], tt_kq_grad[3], q_dot[3], kq_c_q_dot[3], tt_kq_grad_dot[3];
  for (int i = 0; i < 3; ++i) grad[i] = k.c[i] * e[i];  // grad_z1 Psi = C e
  for (int i = 0; i < 3; ++i) kq_grad[i] = k.kq[i] * grad[i];
  RotateBack(c, s, grad, tt_grad);
  RotateBack(c, s, kq_grad, tt_kq_grad);  // T^-1 K_q grad Psi
  Rotate(c, s, nu, q_dot);
  // d/dt [grad Psi] = C q_dot.
  for (int i = 0; i < 3; ++i) kq_c_q_dot[i] = k.kq[i] * (k.c[i] * q_dot[i]);
  RotateBack(c, s, kq_c_q_dot, tt_kq_grad_dot);
  // T^-1 T_dot T^-1 K_q grad Psi = r S T^T K_q grad Psi, S v = (-v_y, v_x, 0); then the three
  // M-terms of Eq. (10), which share one product with M.
  const T rotation_term[3] = {r * -tt_kq_grad[1], r * tt_kq_grad[0], r * 0.0};
  T m_terms[3], m_product[3], d_nu[3], tt_b_hat[3];
  for (int i = 0; i < 3; ++i) {
    m_terms[i] = -k.ki[i] * tt_grad[i] + rotation_term[i] - tt_kq_grad_dot[i];
  }
  MulMat(k.mass, m_terms, m_product);
  MulMat(k.damping, nu, d_nu);
  RotateBack(c, s, k.b_hat, tt_b_hat);
  for (int i = 0; i < 3; ++i) {
    tau[i] = -tt_grad[i] + m_product[i] - k.kp[i] * tt_kq_grad[i] - k.kp[i] * nu[i] + d_nu[i] +
             k.kp[i] * (k.ki[i] * z3[i]) - tt_b_hat[i];
  }
}

/// v clamped to [-limit, limit] (ClosedLoop::Saturate).
template <class T>
DPTUNE_LANES_INLINE T Saturate(const T& v, const T& limit) {
  const T low = -limit;
  const T above = v < low ? low : v;
  return limit < above ? limit : above;
}

template <class T>
DPTUNE_LANES_INLINE T Abs(const T& v) {
  return Map(v, [](double u) { return std::fabs(u); });
}

/// 1 where a > b, else 0.
template <class T>
DPTUNE_LANES_INLINE T Indicator(const T& a, const T& b) {
  if constexpr (kWidth<T> == 1) {
    return a > b ? 1.0 : 0.0;
  } else {
    return a > b ? Splat<T>(1.0) : Splat<T>(0.0);
  }
}

/// The closed loop's right-hand side sys(t, x, dxdt) on state layout N (types.hpp): kStateSize
/// without thruster limits, kSaturatedStateSize with force limits only, kActuatorStateSize with
/// actuator dynamics.
template <int N, class T>
DPTUNE_LANES_INLINE void ClosedLoopRhs(const LoopCoefficients<T>& k, const T& t, const T* x,
                                       T* dxdt) {
  static_assert(N == kStateSize || N == kSaturatedStateSize || N == kActuatorStateSize);
  T c, s;
  SinCos(x[kQ + 2], s, c);
  T e[3], nu[3], tau_cmd[3], tau[3];
  for (int i = 0; i < 3; ++i) e[i] = x[kQ + i] - k.setpoint[i];  // the law's Psi is not periodic
  MulMat(k.mass_inv, x + kP, nu);
  ControlLaw(k, c, s, e, nu, x + kZ3, tau_cmd);
  for (int i = 0; i < 3; ++i) {
    if constexpr (N == kStateSize) {
      tau[i] = tau_cmd[i];
    } else if constexpr (N == kSaturatedStateSize) {
      tau[i] = Saturate(tau_cmd[i], k.max_force[i]);
    } else {
      // The actuator state stays within the limits (it tracks sat(tau_cmd)); the clamp only
      // guards against the integrator's stages overshooting them.
      tau[i] = Saturate(x[kTauApplied + i], k.max_force[i]);
    }
  }
  // Plant (4): q_dot = T M^-1 p, p_dot = -D M^-1 p + tau + T^T b (grad_q H = 0).
  Rotate(c, s, nu, dxdt + kQ);
  T d_nu[3];
  MulMat(k.damping, nu, d_nu);
  for (int i = 0; i < 3; ++i) dxdt[kP + i] = -d_nu[i] + tau[i];
  if (k.any_phase) AddDisturbance(k, t, c, s, dxdt + kP);
  // Update law (11): z3_dot = -T^T C e.
  T ce[3], tt_ce[3];
  for (int i = 0; i < 3; ++i) ce[i] = k.c[i] * e[i];
  RotateBack(c, s, ce, tt_ce);
  for (int i = 0; i < 3; ++i) dxdt[kZ3 + i] = -tt_ce[i];
  // The cost's error: the heading wrapped into [-pi, pi] where configured.
  T cost_heading = e[2];
  if (k.any_wrap) {
    for (int l = 0; l < kWidth<T>; ++l) {
      if (k.wrap_heading[l]) {
        Set(cost_heading, l, std::remainder(Get(e[2], l), 2.0 * std::numbers::pi));
      }
    }
  }
  const T cost_error[3] = {e[0], e[1], cost_heading};
  const T abs_sum = k.weights[0] * Abs(cost_error[0]) + k.weights[1] * Abs(cost_error[1]) +
                    k.weights[2] * Abs(cost_error[2]);
  dxdt[kIse] = k.weights[0] * (cost_error[0] * cost_error[0]) +
               k.weights[1] * (cost_error[1] * cost_error[1]) +
               k.weights[2] * (cost_error[2] * cost_error[2]);
  dxdt[kIae] = abs_sum;
  dxdt[kItae] = t * abs_sum;
  dxdt[kEffort] = tau[0] * tau[0] + tau[1] * tau[1] + tau[2] * tau[2];
  if constexpr (N >= kSaturatedStateSize) {
    for (int i = 0; i < 3; ++i) {
      dxdt[kSaturatedTime + i] = Indicator(Abs(tau_cmd[i]), k.max_force[i]);
    }
  }
  if constexpr (N == kActuatorStateSize) {
    for (int i = 0; i < 3; ++i) {
      const T target = Saturate(tau_cmd[i], k.max_force[i]);
      const T rate = (target - x[kTauApplied + i]) * k.inverse_time_constant;
      dxdt[kTauApplied + i] = Saturate(rate, k.max_rate[i]);
      dxdt[kRateLimitedTime + i] = Indicator(Abs(rate), k.max_rate[i]);
    }
  }
}

}  // namespace dptune::sim::lanes
