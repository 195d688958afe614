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

/// Hairer's DOP853 (Hairer, Norsett & Wanner, Solving ODEs I, section II.10; the coefficients of
/// the authors' dop853.f, as in SciPy's DOP853): an explicit Runge-Kutta method of order 8 with
/// 12 stages, FSAL (the 13th evaluation, f at the new point, is the next step's first stage), an
/// error estimate built from 5th- and 3rd-order embedded solutions, and a 7th-order continuous
/// extension from 3 more stages (rows 13-15 of a). Used by the lanes driver (episode_batch.cpp).
namespace dop853 {
inline constexpr double c[16] = {
    0.0, 0.05260015195876773, 0.0789002279381516, 0.1183503419072274, 0.2816496580927726,
    0.3333333333333333, 0.25, 0.3076923076923077, 0.6512820512820513, 0.6, 0.8571428571428571,
    1.0, 1.0, 0.1, 0.2, 0.7777777777777778
};
// a[s][j], j < s: stage s = x + h sum_j a[s][j] k_j. Rows 13-15: the dense output's stages.
inline constexpr double a[16][16] = {
    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.05260015195876773, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
     0.0},
    {0.0197250569845379, 0.0591751709536137, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0},
    {0.02958758547680685, 0.0, 0.08876275643042054, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0, 0.0},
    {0.2413651341592667, 0.0, -0.8845494793282861, 0.924834003261792, 0.0, 0.0, 0.0, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.037037037037037035, 0.0, 0.0, 0.17082860872947386, 0.12546768756682242, 0.0, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.037109375, 0.0, 0.0, 0.17025221101954405, 0.06021653898045596, -0.017578125, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.03709200011850479, 0.0, 0.0, 0.17038392571223998, 0.10726203044637328,
     -0.015319437748624402, 0.008273789163814023, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.6241109587160757, 0.0, 0.0, -3.3608926294469414, -0.868219346841726, 27.59209969944671,
     20.154067550477894, -43.48988418106996, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.47766253643826434, 0.0, 0.0, -2.4881146199716677, -0.590290826836843,
     21.230051448181193, 15.279233632882423, -33.28821096898486, -0.020331201708508627, 0.0,
     0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
    {-0.9371424300859873, 0.0, 0.0, 5.186372428844064, 1.0914373489967295, -8.149787010746927,
     -18.52006565999696, 22.739487099350505, 2.4936055526796523, -3.0467644718982196, 0.0, 0.0,
     0.0, 0.0, 0.0, 0.0},
    {2.273310147516538, 0.0, 0.0, -10.53449546673725, -2.0008720582248625, -17.9589318631188,
     27.94888452941996, -2.8589982771350235, -8.87285693353063, 12.360567175794303,
     0.6433927460157636, 0.0, 0.0, 0.0, 0.0, 0.0},
    {0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003,
     -5.801203960010585, 0.3111643669578199, -0.1521609496625161, 0.20136540080403034,
     0.04471061572777259, 0.0, 0.0, 0.0, 0.0},
    {0.056167502283047954, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25350021021662483, -0.2462390374708025,
     -0.12419142326381637, 0.15329179827876568, 0.00820105229563469, 0.007567897660545699,
     -0.008298, 0.0, 0.0, 0.0},
    {0.03183464816350214, 0.0, 0.0, 0.0, 0.0, 0.028300909672366776, 0.053541988307438566,
     -0.05492374857139099, 0.0, 0.0, -0.00010834732869724932, 0.0003825710908356584,
     -0.00034046500868740456, 0.1413124436746325, 0.0, 0.0},
    {-0.42889630158379194, 0.0, 0.0, 0.0, 0.0, -4.697621415361164, 7.683421196062599,
     4.06898981839711, 0.3567271874552811, 0.0, 0.0, 0.0, -0.0013990241651590145,
     2.9475147891527724, -9.15095847217987, 0.0},
};
// x_new = x + h sum_j b[j] k_j.
inline constexpr double b[12] = {
    0.054293734116568765, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003,
    -5.801203960010585, 0.3111643669578199, -0.1521609496625161, 0.20136540080403034,
    0.04471061572777259
};
// e3 = b - the 3rd-order weights, e5 = b - the 5th-order weights (f at the new point has weight 0
// in both). The error norm of a step is |h| E5^2 / sqrt(N (E5^2 + 0.01 E3^2)), with Ek the
// scaled norm of the step's sum of ek_j k_j.
inline constexpr double e3[12] = {
    -0.18980075407240762, 0.0, 0.0, 0.0, 0.0, 4.450312892752409, 1.8915178993145003,
    -5.801203960010585, -0.4226823213237919, -0.1521609496625161, 0.20136540080403034,
    0.02265179219836082
};
inline constexpr double e5[12] = {
    0.01312004499419488, 0.0, 0.0, 0.0, 0.0, -1.2251564463762044, -0.4957589496572502,
    1.6643771824549864, -0.35032884874997366, 0.3341791187130175, 0.08192320648511571,
    -0.022355307863886294
};
// The continuous extension: F3..F6 = h sum_j d[r][j] k_j over all 16 stages (see Dop853Dense).
inline constexpr double d[4][16] = {
    {-8.428938276109013, 0.0, 0.0, 0.0, 0.0, 0.5667149535193777, -3.0689499459498917,
     2.38466765651207, 2.117034582445028, -0.871391583777973, 2.2404374302607883,
     0.6315787787694688, -0.08899033645133331, 18.148505520854727, -9.194632392478356,
     -4.436036387594894},
    {10.427508642579134, 0.0, 0.0, 0.0, 0.0, 242.28349177525817, 165.20045171727028,
     -374.5467547226902, -22.113666853125306, 7.733432668472264, -30.674084731089398,
     -9.332130526430229, 15.697238121770845, -31.139403219565178, -9.35292435884448,
     35.81684148639408},
    {19.985053242002433, 0.0, 0.0, 0.0, 0.0, -387.0373087493518, -189.17813819516758,
     527.8081592054236, -11.57390253995963, 6.8812326946963, -1.0006050966910838,
     0.7777137798053443, -2.778205752353508, -60.19669523126412, 84.32040550667716,
     11.99229113618279},
    {-25.69393346270375, 0.0, 0.0, 0.0, 0.0, -154.18974869023643, -231.5293791760455,
     357.6391179106141, 93.40532418362432, -37.45832313645163, 104.0996495089623,
     29.8402934266605, -43.53345659001114, 96.32455395918828, -39.17726167561544,
     -149.72683625798564},
};
}  // namespace dop853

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
