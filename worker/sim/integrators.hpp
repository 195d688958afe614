#pragma once
/// ODE integrators with the odeint stepper shape: a stepper has order() and do_step(); a separate
/// driver owns error control. Systems are callables sys(t, x, dxdt) on fixed-size Eigen vectors.
/// Nothing here allocates: all vectors are fixed-size members or locals.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

namespace dptune::sim {

/// Classical fixed-step Runge-Kutta 4. The caller passes k1 = f(t, x) (cached by the driver).
template <int N>
class Rk4Stepper {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  static constexpr int order() { return 4; }

  template <class System>
  void do_step(System& sys, Vector& x, const Vector& k1, double t, double dt) {
    const double half = 0.5 * dt;
    sys(t + half, x + half * k1, k2_);
    sys(t + half, x + half * k2_, k3_);
    sys(t + dt, x + dt * k3_, k4_);
    x += (dt / 6.0) * (k1 + 2.0 * k2_ + 2.0 * k3_ + k4_);
  }

 private:
  Vector k2_, k3_, k4_;
};

/// The Dormand-Prince 5(4) tableau (as MATLAB ode45), shared by DormandPrince45Stepper and the
/// episodes in SIMD lanes (episode_batch.cpp).
namespace dormand_prince {
constexpr double a21 = 1.0 / 5.0;
constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                 a54 = -212.0 / 729.0;
constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                 a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                 b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
// e = b(5th) - b(4th).
constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                 e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;

/// Shampine's 4th-order continuous extension (MATLAB ntrp45): the solution at theta of a step is
/// x + h (w1 k1 + w3 k3 + w4 k4 + w5 k5 + w6 k6 + w7 k7).
struct DenseWeights {
  double w1, w3, w4, w5, w6, w7;
};
inline DenseWeights DenseOutputWeights(double theta) {
  const double s = theta, s2 = s * s, s3 = s2 * s, s4 = s3 * s;
  // weight_i(s) = sum_j BI(i, j) s^j.
  return {s - 183.0 / 64.0 * s2 + 37.0 / 12.0 * s3 - 145.0 / 128.0 * s4,
          1500.0 / 371.0 * s2 - 1000.0 / 159.0 * s3 + 1000.0 / 371.0 * s4,
          -125.0 / 32.0 * s2 + 125.0 / 12.0 * s3 - 375.0 / 64.0 * s4,
          9477.0 / 3392.0 * s2 - 729.0 / 106.0 * s3 + 25515.0 / 6784.0 * s4,
          -11.0 / 7.0 * s2 + 11.0 / 3.0 * s3 - 55.0 / 28.0 * s4,
          1.5 * s2 - 4.0 * s3 + 2.5 * s4};
}
}  // namespace dormand_prince

/// Dormand-Prince 5(4) (as MATLAB ode45): FSAL, 6 new evaluations per trial step, a 4th-order
/// embedded error estimate and Shampine's 4th-order continuous extension (MATLAB ntrp45).
template <int N>
class DormandPrince45Stepper {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  static constexpr int order() { return 5; }

  /// One trial step from (t, x) with k1 = f(t, x). Writes the 5th-order solution, its derivative
  /// (the next step's k1) and the error estimate (5th minus 4th order). Keeps the stages for
  /// Interpolate() on this step.
  template <class System>
  void do_step(System& sys, const Vector& x, const Vector& k1, double t, double dt,
               Vector& x_new, Vector& k7, Vector& error) {
    using namespace dormand_prince;
    x_ = x;
    k1_ = k1;
    dt_ = dt;
    sys(t + dt / 5.0, x + dt * (a21 * k1), k2_);
    sys(t + 3.0 * dt / 10.0, x + dt * (a31 * k1 + a32 * k2_), k3_);
    sys(t + 4.0 * dt / 5.0, x + dt * (a41 * k1 + a42 * k2_ + a43 * k3_), k4_);
    sys(t + 8.0 * dt / 9.0, x + dt * (a51 * k1 + a52 * k2_ + a53 * k3_ + a54 * k4_), k5_);
    sys(t + dt, x + dt * (a61 * k1 + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_), k6_);
    x_new = x + dt * (b1 * k1 + b3 * k3_ + b4 * k4_ + b5 * k5_ + b6 * k6_);
    sys(t + dt, x_new, k7);
    k7_ = k7;
    error = dt * (e1 * k1 + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7);
  }

  /// The solution at t + theta*dt (0 <= theta <= 1) of the last do_step.
  Vector Interpolate(double theta) const {
    const dormand_prince::DenseWeights w = dormand_prince::DenseOutputWeights(theta);
    return x_ + dt_ * (w.w1 * k1_ + w.w3 * k3_ + w.w4 * k4_ + w.w5 * k5_ + w.w6 * k6_ +
                       w.w7 * k7_);
  }

 private:
  Vector x_, k1_, k2_, k3_, k4_, k5_, k6_, k7_;
  double dt_ = 0.0;
};

struct AdaptiveOptions {
  double rtol = 1e-6;
  double atol = 1e-9;
  double max_step = std::numeric_limits<double>::infinity();
  double initial_step = 0.0;  ///< 0 = automatic (Hairer, Norsett & Wanner's starting step)
  /// 0: I control, the step factor 0.9 err^(-1/5) (MATLAB's ode45, SciPy's RK45). > 0: PI control
  /// (Gustafsson 1991), 0.9 err^(-(1/5 - 0.75 beta)) err_prev^beta after an accepted step, with
  /// err_prev the previous accepted step's error (at least 1e-4); kPiBeta is Hairer's DOPRI5 value.
  double pi_beta = 0.0;
};

/// The PI controller's beta of Hairer & Wanner's DOPRI5 (Solving ODEs I, section II.4).
inline constexpr double kPiBeta = 0.04;

enum class StepOutcome { kAccepted, kStepSizeUnderflow };

/// Error-controlled driver for DormandPrince45Stepper: RMS error norm with weights
/// atol + rtol*max(|x_old|, |x_new|), step factor 0.9 * err^(-1/5) (or the PI factor, see
/// AdaptiveOptions::pi_beta) within [0.2, 10], and no growth right after a rejection. A rejected
/// step is retried at h * max(0.2, 0.9 err^(-1/5)) under either control.
template <int N>
class AdaptiveDriver {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  explicit AdaptiveDriver(const AdaptiveOptions& options) : options_(options) {}

  /// Starts (or restarts after a change of the right-hand side) at (t0, x0). Keeps the last step
  /// size as the first guess when restarting.
  template <class System>
  void Start(System& sys, double t0, const Vector& x0) {
    t_ = t_prev_ = t0;
    x_ = x0;
    err_prev_ = kErrPrevFloor;  // the error history is of the right-hand side before
    sys(t_, x_, f_);
    ++rhs_evaluations_;
    if (h_ <= 0.0) h_ = options_.initial_step > 0.0 ? options_.initial_step : InitialStep(sys);
  }

  /// Advances by one accepted step, never past t_limit.
  template <class System>
  StepOutcome Step(System& sys, double t_limit) {
    bool rejected = false;
    for (;;) {
      const double min_step = 16.0 * std::numeric_limits<double>::epsilon() *
                              std::max(1.0, std::abs(t_));
      double h = std::min(h_, options_.max_step);
      bool last = false;
      if (t_ + h >= t_limit || t_limit - (t_ + h) < min_step) {
        h = t_limit - t_;
        last = true;
      }
      if (h < min_step) return StepOutcome::kStepSizeUnderflow;
      stepper_.do_step(sys, x_, f_, t_, h, x_new_, f_new_, error_);
      rhs_evaluations_ += 6;
      const double err = ErrorNorm();
      if (err <= 1.0) {
        double factor = 10.0;
        if (err > 0.0) {
          factor = options_.pi_beta > 0.0 ? 0.9 * std::pow(err, -(0.2 - 0.75 * options_.pi_beta)) *
                                                std::pow(err_prev_, options_.pi_beta)
                                          : 0.9 * std::pow(err, -0.2);
        }
        err_prev_ = std::max(err, kErrPrevFloor);
        factor = std::clamp(factor, 0.2, rejected ? 1.0 : 10.0);
        t_prev_ = t_;
        t_ = last ? t_limit : t_ + h;
        x_ = x_new_;
        f_ = f_new_;
        last_h_ = h;
        // A clipped last step says nothing about the achievable step: keep the larger one.
        h_ = last ? std::max(h_, h * factor) : h * factor;
        ++accepted_;
        return StepOutcome::kAccepted;
      }
      if (!std::isfinite(err)) {
        h_ = h * 0.2;
      } else {
        h_ = h * std::max(0.2, 0.9 * std::pow(err, -0.2));
      }
      rejected = true;
      ++rejected_;
    }
  }

  /// The solution at t in [t_prev(), t()] (dense output of the last accepted step).
  Vector Interpolate(double t) const {
    if (last_h_ <= 0.0 || t >= t_) return x_;
    return stepper_.Interpolate((t - t_prev_) / last_h_);
  }

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vector& x() const { return x_; }
  const Vector& dxdt() const { return f_; }
  int64_t rhs_evaluations() const { return rhs_evaluations_; }
  int64_t accepted_steps() const { return accepted_; }
  int64_t rejected_steps() const { return rejected_; }

 private:
  double ErrorNorm() const {
    const Vector scale = (options_.atol + options_.rtol * x_.cwiseAbs().cwiseMax(x_new_.cwiseAbs())
                                                          .array())
                             .matrix();
    return std::sqrt((error_.cwiseQuotient(scale)).squaredNorm() / N);
  }

  template <class System>
  double InitialStep(System& sys) {
    const Vector scale = (options_.atol + options_.rtol * x_.cwiseAbs().array()).matrix();
    const double d0 = std::sqrt(x_.cwiseQuotient(scale).squaredNorm() / N);
    const double d1 = std::sqrt(f_.cwiseQuotient(scale).squaredNorm() / N);
    const double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    Vector f1;
    sys(t_ + h0, Vector(x_ + h0 * f_), f1);
    ++rhs_evaluations_;
    const double d2 = std::sqrt((f1 - f_).cwiseQuotient(scale).squaredNorm() / N) / h0;
    const double dmax = std::max(d1, d2);
    const double h1 = dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 0.2);
    return std::min({100.0 * h0, h1, options_.max_step});
  }

  static constexpr double kErrPrevFloor = 1e-4;  // Hairer's DOPRI5: facold >= 1e-4

  AdaptiveOptions options_;
  DormandPrince45Stepper<N> stepper_;
  double t_ = 0.0, t_prev_ = 0.0, h_ = 0.0, last_h_ = 0.0, err_prev_ = kErrPrevFloor;
  Vector x_, f_, x_new_, f_new_, error_;
  int64_t rhs_evaluations_ = 0, accepted_ = 0, rejected_ = 0;
};

/// Fixed-step RK4 driver with the same interface as AdaptiveDriver (steps clipped to t_limit)
/// and cubic Hermite dense output from the derivatives at both ends of a step.
template <int N>
class FixedStepDriver {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  explicit FixedStepDriver(double dt) : dt_(dt) {}

  template <class System>
  void Start(System& sys, double t0, const Vector& x0) {
    t_ = t_prev_ = t_start_ = t0;
    steps_since_start_ = 0;
    x_ = x_prev_ = x0;
    sys(t_, x_, f_);
    f_prev_ = f_;
    ++rhs_evaluations_;
  }

  /// Step n of a segment ends at t_start + n dt (no accumulated round-off); the last one is
  /// clipped to t_limit, and a remainder below 1e-6 dt is merged into it.
  template <class System>
  StepOutcome Step(System& sys, double t_limit) {
    double t_next = t_start_ + static_cast<double>(steps_since_start_ + 1) * dt_;
    const bool last = t_next >= t_limit - 1e-6 * dt_;
    if (last) t_next = t_limit;
    x_prev_ = x_;
    f_prev_ = f_;
    t_prev_ = t_;
    stepper_.do_step(sys, x_, f_, t_, t_next - t_);
    t_ = t_next;
    ++steps_since_start_;
    sys(t_, x_, f_);
    rhs_evaluations_ += 4;
    ++accepted_;
    return StepOutcome::kAccepted;
  }

  Vector Interpolate(double t) const {
    const double h = t_ - t_prev_;
    if (h <= 0.0 || t >= t_) return x_;
    const double s = (t - t_prev_) / h, s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * x_prev_ + (s3 - 2 * s2 + s) * h * f_prev_ +
           (-2 * s3 + 3 * s2) * x_ + (s3 - s2) * h * f_;
  }

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vector& x() const { return x_; }
  int64_t rhs_evaluations() const { return rhs_evaluations_; }
  int64_t accepted_steps() const { return accepted_; }
  int64_t rejected_steps() const { return 0; }

 private:
  double dt_;
  Rk4Stepper<N> stepper_;
  double t_ = 0.0, t_prev_ = 0.0, t_start_ = 0.0;
  int64_t steps_since_start_ = 0;
  Vector x_, x_prev_, f_, f_prev_;
  int64_t rhs_evaluations_ = 0, accepted_ = 0;
};

}  // namespace dptune::sim
