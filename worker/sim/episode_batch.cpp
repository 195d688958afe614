// Dormand-Prince and DOP853 episodes of every state layout in SIMD lanes (episode_batch.hpp).
// The step control is AdaptiveDriver's (integrators.hpp) and the episode loop Integrate's
// (episode_loop.hpp), per lane; the trial step's stages, right-hand sides and error norm are
// vector operations over all lanes.
#include "worker/sim/episode_batch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "worker/sim/closed_loop_lanes.hpp"
#include "worker/sim/episode_loop.hpp"
#include "worker/sim/integrators.hpp"
#include "worker/sim/lanes.hpp"

namespace dptune::sim {

namespace {

using lanes::Get;
using lanes::Lanes;
using lanes::LoopCoefficients;
using lanes::Set;

constexpr double kErrPrevFloor = 1e-4;  // Hairer's DOPRI5: facold >= 1e-4 (AdaptiveDriver)

// The width whose trial steps have an AVX2 form (4 doubles in a 256-bit register).
constexpr int kAvx2Width = 4;

#if defined(__x86_64__)
#define DPTUNE_TARGET_AVX2 __attribute__((target("avx2")))
bool HasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#else
#define DPTUNE_TARGET_AVX2
bool HasAvx2() { return false; }
#endif

// The methods the lanes run (IntegratorKind's adaptive ones): Dormand-Prince 5(4) and DOP853.
enum class Method { kDormandPrince, kDop853 };

Method MethodOf(const EpisodeSpec& spec) {
  return spec.integrator.kind == IntegratorKind::kDop853 ? Method::kDop853
                                                         : Method::kDormandPrince;
}

// The per-lane part of AdaptiveDriver and Integrate: one episode's step control and loop state.
struct Lane {
  int job = -1;  // -1: idle (its trial steps are computed and ignored)
  const EpisodeSpec* spec = nullptr;
  LoopCoefficients<double> own;  // this lane's coefficients, for its one-lane evaluations
  EpisodeResult result;
  // Step control.
  double t = 0.0, t_prev = 0.0, h = 0.0, last_h = 0.0, err_prev = kErrPrevFloor;
  double rtol = 0.0, atol = 0.0, max_step = 0.0, pi_beta = 0.0;
  bool in_step = false;  // between a Step's first trial and its acceptance
  bool dense_ready = false;  // DOP853: dense_ holds this lane's last accepted step's extension
  bool rejected = false;
  bool last = false;     // the trial ends the phase
  double trial_h = 0.0;
  // Episode loop.
  size_t phase = 0;
  double t_end = 0.0;  // of the phase
  int bound_state = kIse;
  double bound = 0.0, running = 0.0, effort_scale = 1.0;
};

template <int N, int W, Method M>
class LaneIntegrator {
  using T = Lanes<W>;
  static constexpr bool kDop853 = M == Method::kDop853;
  // New right-hand sides per trial step (FSAL: the last one is the next step's first stage).
  static constexpr int kRhsPerTrial = kDop853 ? 12 : 6;
  // The step factor's exponent, 1 / (the error estimate's order + 1), as ode45's and SciPy's.
  static constexpr double kErrorExponent = kDop853 ? 1.0 / 8.0 : 0.2;
  // PI control's exponent is kErrorExponent - kPiShare beta (Hairer's dopri5.f and dop853.f).
  static constexpr double kPiShare = kDop853 ? 0.2 : 0.75;
  // The stage holding f at the new point, and the stages kept (DOP853: with its dense output's).
  static constexpr int kLast = kDop853 ? 12 : 6;
  static constexpr int kStagesKept = kDop853 ? 16 : 7;

 public:
  explicit LaneIntegrator(bool allow_avx2 = true) : allow_avx2_(allow_avx2) {}

  /// Runs jobs[i] into out[i]. A trajectory (W == 1 only) is recorded through `recorder`.
  void Run(std::span<const EpisodeJob> jobs, std::span<EpisodeResult> out,
           internal::Recorder<N>* recorder = nullptr) {
    jobs_ = jobs;
    out_ = out;
    recorder_ = recorder;
    next_job_ = 0;
    if constexpr (W == kAvx2Width) avx2_ = allow_avx2_ && HasAvx2();
    for (int l = 0; l < W; ++l) Fill(l);
    for (;;) {
      bool any = false;
      for (int l = 0; l < W; ++l) any = any || lanes_[l].job >= 0;
      if (!any) return;
      Trial();
      for (int l = 0; l < W; ++l) {
        if (lanes_[l].job >= 0) AfterTrial(l);
      }
    }
  }

  /// Dense output of lane l's last accepted step (AdaptiveDriver::Interpolate; DOP853: its
  /// 7th-order continuous extension, whose 3 extra stages are evaluated on the first call).
  StateOf<N> Interpolate(int l, double t) {
    const Lane& lane = lanes_[l];
    StateOf<N> out;
    if (lane.last_h <= 0.0 || t >= lane.t) {
      for (int i = 0; i < N; ++i) out[i] = Get(x_[i], l);
      return out;
    }
    const double theta = (t - lane.t_prev) / lane.last_h;
    if constexpr (kDop853) {
      Dop853Dense(l);
      // F0 + (1 - theta) (F1 + theta (F2 + (1 - theta) (F3 + ...))) times theta, innermost F6.
      for (int i = 0; i < N; ++i) {
        double y = 0.0;
        for (int r = 6; r >= 0; --r) {
          y += dense_[r][i];
          y *= (r % 2 == 0) ? theta : 1.0 - theta;
        }
        out[i] = Get(x_old_[i], l) + y;
      }
      return out;
    } else {
      using namespace dormand_prince;
      const DenseWeights w = DenseOutputWeights(theta);
      const double dt = lane.last_h;
      for (int i = 0; i < N; ++i) {
        out[i] = Get(x_old_[i], l) +
                 dt * (w.w1 * Get(k_[0][i], l) + w.w3 * Get(k_[2][i], l) +
                       w.w4 * Get(k_[3][i], l) + w.w5 * Get(k_[4][i], l) +
                       w.w6 * Get(k_[5][i], l) + w.w7 * Get(k_[6][i], l));
      }
      return out;
    }
  }

  double LaneTime(int l) const { return lanes_[l].t; }

 private:
  // The recorder's view of lane 0 (it asks for t() and Interpolate(t)).
  struct View {
    LaneIntegrator* self;
    double t() const { return self->LaneTime(0); }
    StateOf<N> Interpolate(double t) const { return self->Interpolate(0, t); }
  };

  // Puts the next job into lane l, or leaves it idle.
  void Fill(int l) {
    Lane& lane = lanes_[l];
    if (next_job_ >= jobs_.size()) {
      // Idle: its trial steps are of a harmless state (zero, no disturbance, unit tolerances).
      lane.job = -1;
      lane.trial_h = 0.0;
      for (int i = 0; i < N; ++i) {
        Set(x_[i], l, 0.0);
        Set(f_[i], l, 0.0);
      }
      coefficients_.SetPhase(l, nullptr);
      Set(rtol_, l, 1.0);
      Set(atol_, l, 1.0);
      return;
    }
    const size_t j = next_job_++;
    const EpisodeSpec& spec = *jobs_[j].spec;
    const EpisodeOptions& options = jobs_[j].options;
    lane = Lane{};
    lane.job = static_cast<int>(j);
    lane.spec = &spec;
    lane.own = ClosedLoop(spec).coefficients();
    coefficients_.SetLane(l, lane.own);
    const IntegratorParams& ip = spec.integrator;
    lane.rtol = ip.rtol;
    lane.atol = ip.atol;
    lane.pi_beta = ip.step_control == StepControl::kProportionalIntegral ? kPiBeta : 0.0;
    lane.max_step = ip.max_step_s > 0.0 ? ip.max_step_s : spec.scenario.t_final_s / 10.0;
    Set(rtol_, l, lane.rtol);
    Set(atol_, l, lane.atol);
    // Integrate's bound: in the model's units, with the rounding margin.
    static_assert(kIae == kIse + 1 && kItae == kIse + 2 && kEffort == kIse + 3);
    lane.bound_state = kIse + static_cast<int>(options.bound_on);
    lane.effort_scale = spec.units.force_scale() * spec.units.force_scale();
    lane.bound = options.cost_bound;
    if (options.bound_on == CostIntegral::kControlEffort) lane.bound /= lane.effort_scale;
    lane.bound *= 1.0 + kPruneMargin;
    const StateOf<N> x0 = internal::InitialState<N>(spec.scenario);
    for (int i = 0; i < N; ++i) Set(x_[i], l, x0[i]);
    lane.running = x0[lane.bound_state];
    lane.t = 0.0;
    lane.phase = 0;
    if (!BeginPhase(l)) Finish(l);
  }

  // Starts the first phase from lane.phase on that ends after lane.t (Integrate's phase loop);
  // false when none is left.
  bool BeginPhase(int l) {
    Lane& lane = lanes_[l];
    const auto& phases = lane.spec->disturbance.phases;
    const double t_final = lane.spec->scenario.t_final_s;
    const size_t segments = std::max<size_t>(1, phases.size());
    for (; lane.phase < segments && lane.t < t_final; ++lane.phase) {
      double t_end = t_final;
      if (lane.phase + 1 < phases.size()) {
        t_end = std::min(t_final, phases[lane.phase + 1].start_time_s);
      }
      if (t_end <= lane.t) continue;
      lane.t_end = t_end;
      const DisturbancePhase* p = phases.empty() ? nullptr : &phases[lane.phase];
      lane.own.SetPhase(0, p);
      coefficients_.SetPhase(l, p);
      Start(l);
      if (lane.t == 0.0 && recorder_ != nullptr) recorder_->Emit(View{this});
      return true;
    }
    return false;
  }

  // AdaptiveDriver::Start on lane l.
  void Start(int l) {
    Lane& lane = lanes_[l];
    lane.t_prev = lane.t;
    lane.err_prev = kErrPrevFloor;
    lane.in_step = false;
    double x[N], f[N];
    for (int i = 0; i < N; ++i) x[i] = Get(x_[i], l);
    lanes::ClosedLoopRhs<N>(lane.own, lane.t, x, f);
    ++lane.result.rhs_evaluations;
    for (int i = 0; i < N; ++i) Set(f_[i], l, f[i]);
    if (lane.h <= 0.0) lane.h = InitialStep(lane, x, f);
  }

  // AdaptiveDriver::InitialStep (Hairer, Norsett & Wanner's starting step) on one lane.
  static double InitialStep(Lane& lane, const double* x, const double* f) {
    double scale[N], d0 = 0.0, d1 = 0.0;
    for (int i = 0; i < N; ++i) scale[i] = lane.atol + lane.rtol * std::fabs(x[i]);
    for (int i = 0; i < N; ++i) d0 += (x[i] / scale[i]) * (x[i] / scale[i]);
    for (int i = 0; i < N; ++i) d1 += (f[i] / scale[i]) * (f[i] / scale[i]);
    d0 = std::sqrt(d0 / N);
    d1 = std::sqrt(d1 / N);
    const double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    double x1[N], f1[N];
    for (int i = 0; i < N; ++i) x1[i] = x[i] + h0 * f[i];
    lanes::ClosedLoopRhs<N>(lane.own, lane.t + h0, x1, f1);
    ++lane.result.rhs_evaluations;
    double d2 = 0.0;
    for (int i = 0; i < N; ++i) {
      const double q = (f1[i] - f[i]) / scale[i];
      d2 += q * q;
    }
    d2 = std::sqrt(d2 / N) / h0;
    const double dmax = std::max(d1, d2);
    const double h1 =
        dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, kErrorExponent);
    return std::min({100.0 * h0, h1, lane.max_step});
  }

  // Chooses lane l's next trial step (the top of AdaptiveDriver::Step's loop, and Integrate's
  // step limit before a Step); false when the lane has finished instead.
  bool PrepareTrial(int l) {
    Lane& lane = lanes_[l];
    if (!lane.in_step) {
      if (lane.result.steps >= lane.spec->integrator.max_steps) {
        lane.result.status = EpisodeStatus::kTooManySteps;
        return false;
      }
      lane.in_step = true;
      lane.rejected = false;
    }
    const double min_step =
        16.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(lane.t));
    double h = std::min(lane.h, lane.max_step);
    lane.last = false;
    if (lane.t + h >= lane.t_end || lane.t_end - (lane.t + h) < min_step) {
      h = lane.t_end - lane.t;
      lane.last = true;
    }
    if (h < min_step) {
      lane.result.status = EpisodeStatus::kStepSizeUnderflow;
      return false;
    }
    lane.trial_h = h;
    return true;
  }

  // One trial step of every lane (DormandPrince45Stepper::do_step, or DOP853's) and its error
  // norm.
  void Trial() {
    for (int l = 0; l < W; ++l) {
      // A lane that finished here is refilled (or left idle) before the vector step.
      while (lanes_[l].job >= 0 && !PrepareTrial(l)) {
        Finish(l);
      }
      Set(t_, l, lanes_[l].t);
      Set(h_, l, lanes_[l].job >= 0 ? lanes_[l].trial_h : 0.0);
    }
    if constexpr (W == kAvx2Width) {
      if (avx2_) return StagesAvx2();
    }
    Stages();
  }

  // The stages compiled for AVX2 (4 lanes in one register), chosen at run time where the CPU
  // has it. No FMA (the target is "avx2" alone): the same bits as the baseline form.
  DPTUNE_TARGET_AVX2 void StagesAvx2() { Stages(); }

  DPTUNE_LANES_INLINE void Stages() {
    if constexpr (kDop853) {
      Dop853Stages();
    } else {
      DormandPrinceStages();
    }
  }

  DPTUNE_LANES_INLINE void DormandPrinceStages() {
    using namespace dormand_prince;
    const T t = t_, h = h_;
    T(&k1)[N] = k_[0];
    T(&k2)[N] = k_[1];
    T(&k3)[N] = k_[2];
    T(&k4)[N] = k_[3];
    T(&k5)[N] = k_[4];
    T(&k6)[N] = k_[5];
    T(&k7)[N] = k_[6];
    for (int i = 0; i < N; ++i) {
      x_old_[i] = x_[i];
      k1[i] = f_[i];
    }
    const LoopCoefficients<T>& k = coefficients_;
    for (int i = 0; i < N; ++i) stage_[i] = x_[i] + h * (a21 * k1[i]);
    lanes::ClosedLoopRhs<N>(k, T(t + h / 5.0), stage_, k2);
    for (int i = 0; i < N; ++i) stage_[i] = x_[i] + h * (a31 * k1[i] + a32 * k2[i]);
    lanes::ClosedLoopRhs<N>(k, T(t + 3.0 * h / 10.0), stage_, k3);
    for (int i = 0; i < N; ++i) {
      stage_[i] = x_[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    }
    lanes::ClosedLoopRhs<N>(k, T(t + 4.0 * h / 5.0), stage_, k4);
    for (int i = 0; i < N; ++i) {
      stage_[i] = x_[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    }
    lanes::ClosedLoopRhs<N>(k, T(t + 8.0 * h / 9.0), stage_, k5);
    for (int i = 0; i < N; ++i) {
      stage_[i] = x_[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] +
                               a65 * k5[i]);
    }
    lanes::ClosedLoopRhs<N>(k, T(t + h), stage_, k6);
    for (int i = 0; i < N; ++i) {
      x_new_[i] = x_[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] +
                               b6 * k6[i]);
    }
    lanes::ClosedLoopRhs<N>(k, T(t + h), x_new_, k7);
    // RMS error norm with weights atol + rtol max(|x_old|, |x_new|).
    T sum{};
    for (int i = 0; i < N; ++i) {
      const T error = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] +
                           e7 * k7[i]);
      const T scale = atol_ + rtol_ * lanes::Max(lanes::Abs(x_[i]), lanes::Abs(x_new_[i]));
      const T q = error / scale;
      sum += q * q;
    }
    err_ = lanes::Map(T(sum / static_cast<double>(N)), [](double v) { return std::sqrt(v); });
  }

  // DOP853's trial step (SciPy's rk_step and _estimate_error_norm, per lane): stages 1-11 and f
  // at the new point (k_[12]). Each sum skips the tableau's zeros, at compile time.
  DPTUNE_LANES_INLINE void Dop853Stages() {
    for (int i = 0; i < N; ++i) {
      x_old_[i] = x_[i];
      k_[0][i] = f_[i];
    }
    Dop853Stage<1>();
    Dop853Stage<2>();
    Dop853Stage<3>();
    Dop853Stage<4>();
    Dop853Stage<5>();
    Dop853Stage<6>();
    Dop853Stage<7>();
    Dop853Stage<8>();
    Dop853Stage<9>();
    Dop853Stage<10>();
    Dop853Stage<11>();
    const T t = t_, h = h_;
    for (int i = 0; i < N; ++i) {
      x_new_[i] = x_[i] + h * Sum<Weights::kSolution, 0>(i, Upto<12>{});
    }
    lanes::ClosedLoopRhs<N>(coefficients_, T(t + h), x_new_, k_[12]);
    T sum5{}, sum3{};
    for (int i = 0; i < N; ++i) {
      const T scale = atol_ + rtol_ * lanes::Max(lanes::Abs(x_[i]), lanes::Abs(x_new_[i]));
      const T e5 = Sum<Weights::kError5, 0>(i, Upto<12>{}) / scale;
      const T e3 = Sum<Weights::kError3, 0>(i, Upto<12>{}) / scale;
      sum5 += e5 * e5;
      sum3 += e3 * e3;
    }
    for (int l = 0; l < W; ++l) {
      const double s5 = Get(sum5, l), s3 = Get(sum3, l);
      const double denominator = s5 + 0.01 * s3;
      Set(err_, l,
          denominator > 0.0 ? std::fabs(Get(h, l)) * s5 / std::sqrt(denominator * N) : 0.0);
    }
  }

  template <int S>
  using Upto = std::make_integer_sequence<int, S>;

  // The weights of a DOP853 sum over the stages: a stage's (row S of a), the solution's (b), the
  // 5th- and the 3rd-order error estimates' (e5, e3).
  enum class Weights { kStage, kSolution, kError5, kError3 };
  template <Weights K, int S>
  static constexpr double Weight(int j) {
    if constexpr (K == Weights::kStage) return dop853::a[S][j];
    if constexpr (K == Weights::kSolution) return dop853::b[j];
    if constexpr (K == Weights::kError5) return dop853::e5[j];
    return dop853::e3[j];
  }

  // sum_j w_j k_j[i] over the j in J whose weight is nonzero (the first always is).
  template <Weights K, int S, int... J>
  DPTUNE_LANES_INLINE T Sum(int i, std::integer_sequence<int, J...>) const {
    static_assert(Weight<K, S>(0) != 0.0);
    T sum = Weight<K, S>(0) * k_[0][i];
    (AddTerm<K, S, J>(sum, i), ...);
    return sum;
  }
  template <Weights K, int S, int J>
  DPTUNE_LANES_INLINE void AddTerm(T& sum, int i) const {
    if constexpr (J > 0 && Weight<K, S>(J) != 0.0) sum += Weight<K, S>(J) * k_[J][i];
  }

  // Stage S: k_S = f(t + c_S h, x + h sum_{j<S} a_Sj k_j).
  template <int S>
  DPTUNE_LANES_INLINE void Dop853Stage() {
    const T t = t_, h = h_;
    for (int i = 0; i < N; ++i) {
      stage_[i] = x_[i] + h * Sum<Weights::kStage, S>(i, Upto<S>{});
    }
    lanes::ClosedLoopRhs<N>(coefficients_, T(t + dop853::c[S] * h), stage_, k_[S]);
  }

  // DOP853's continuous extension of lane l's last accepted step (SciPy's _dense_output_impl):
  // stages 13-15 on the one lane, then dense_[0..6][i]. Once per accepted step.
  void Dop853Dense(int l) {
    Lane& lane = lanes_[l];
    if (lane.dense_ready) return;
    for (Lane& other : lanes_) other.dense_ready = false;  // dense_ holds one lane's extension
    lane.dense_ready = true;
    const double h = lane.last_h;
    double k[16][N];
    for (int s = 0; s <= kLast; ++s) {
      for (int i = 0; i < N; ++i) k[s][i] = Get(k_[s][i], l);
    }
    for (int s = 13; s < 16; ++s) {
      double x[N];
      for (int i = 0; i < N; ++i) {
        double sum = 0.0;
        for (int j = 0; j < s; ++j) sum += dop853::a[s][j] * k[j][i];
        x[i] = Get(x_old_[i], l) + h * sum;
      }
      lanes::ClosedLoopRhs<N>(lane.own, lane.t_prev + dop853::c[s] * h, x, k[s]);
      ++lane.result.rhs_evaluations;
    }
    for (int i = 0; i < N; ++i) {
      const double dy = Get(x_[i], l) - Get(x_old_[i], l);
      const double f_old = k[0][i], f_new = k[kLast][i];
      dense_[0][i] = dy;
      dense_[1][i] = h * f_old - dy;
      dense_[2][i] = 2.0 * dy - h * (f_new + f_old);
      for (int r = 0; r < 4; ++r) {
        double sum = 0.0;
        for (int j = 0; j < 16; ++j) sum += dop853::d[r][j] * k[j][i];
        dense_[3 + r][i] = h * sum;
      }
    }
  }

  // The rest of AdaptiveDriver::Step and Integrate's loop for lane l after a trial.
  void AfterTrial(int l) {
    Lane& lane = lanes_[l];
    const double h = lane.trial_h;
    const double err = Get(err_, l);
    lane.result.rhs_evaluations += kRhsPerTrial;
    if (!(err <= 1.0)) {
      lane.h = std::isfinite(err) ? h * std::max(0.2, 0.9 * std::pow(err, -kErrorExponent))
                                  : h * 0.2;
      lane.rejected = true;
      ++lane.result.rejected_steps;
      return;
    }
    double factor = 10.0;
    if (err > 0.0) {
      factor = lane.pi_beta > 0.0
                   ? 0.9 * std::pow(err, -(kErrorExponent - kPiShare * lane.pi_beta)) *
                         std::pow(lane.err_prev, lane.pi_beta)
                   : 0.9 * std::pow(err, -kErrorExponent);
    }
    lane.err_prev = std::max(err, kErrPrevFloor);
    factor = std::clamp(factor, 0.2, lane.rejected ? 1.0 : 10.0);
    lane.t_prev = lane.t;
    lane.t = lane.last ? lane.t_end : lane.t + h;
    for (int i = 0; i < N; ++i) {
      Set(x_[i], l, Get(x_new_[i], l));
      Set(f_[i], l, Get(k_[kLast][i], l));
    }
    lane.last_h = h;
    lane.dense_ready = false;
    lane.h = lane.last ? std::max(lane.h, h * factor) : h * factor;
    ++lane.result.steps;
    lane.in_step = false;
    // Integrate: check the state (internal::CheckState's rule), record, the running bound.
    lane.result.status = CheckLane(l, lane.spec->integrator.divergence_bound);
    if (lane.result.status != EpisodeStatus::kOk) return Finish(l);
    if (recorder_ != nullptr) recorder_->Emit(View{this});
    const double value = Get(x_[lane.bound_state], l);
    if (value < lane.running) {
      ++lane.result.decreasing_steps;
      lane.result.total_decrease += lane.running - value;
    }
    lane.running = value;
    if (lane.running >= lane.bound) {
      lane.result.status = EpisodeStatus::kPruned;
      return Finish(l);
    }
    if (lane.t < lane.t_end) return;
    ++lane.phase;
    if (!BeginPhase(l)) Finish(l);
  }

  // internal::CheckState on lane l's state: non-finite anywhere, else diverged where a dynamic
  // state's magnitude exceeds the bound.
  EpisodeStatus CheckLane(int l, double bound) const {
    bool diverged = false;
    for (int i = 0; i < N; ++i) {
      const double v = Get(x_[i], l);
      if (!std::isfinite(v)) return EpisodeStatus::kNonFinite;
      if (i < kDynamicSize && std::abs(v) > bound) diverged = true;
    }
    return diverged ? EpisodeStatus::kDiverged : EpisodeStatus::kOk;
  }

  // Writes lane l's result and refills the lane.
  void Finish(int l) {
    Lane& lane = lanes_[l];
    EpisodeResult& r = lane.result;
    r.t_end = lane.t;
    r.ise = Get(x_[kIse], l);
    r.iae = Get(x_[kIae], l);
    r.itae = Get(x_[kItae], l);
    r.effort = Get(x_[kEffort], l) * lane.effort_scale;
    if constexpr (N >= kSaturatedStateSize) {
      for (int i = 0; i < 3; ++i) r.saturated_time_s[i] = Get(x_[kSaturatedTime + i], l);
    }
    if constexpr (N == kActuatorStateSize) {
      for (int i = 0; i < 3; ++i) r.rate_limited_time_s[i] = Get(x_[kRateLimitedTime + i], l);
    }
    if (recorder_ != nullptr) {
      // The trajectory was recorded into out_[job] directly; keep it.
      r.trajectory = std::move(out_[static_cast<size_t>(lane.job)].trajectory);
    }
    out_[static_cast<size_t>(lane.job)] = std::move(r);
    Fill(l);
  }

  std::span<const EpisodeJob> jobs_;
  std::span<EpisodeResult> out_;
  internal::Recorder<N>* recorder_ = nullptr;
  size_t next_job_ = 0;
  Lane lanes_[W];
  LoopCoefficients<T> coefficients_;
  bool allow_avx2_ = true;
  bool avx2_ = false;  // W == kAvx2Width, allowed, and the CPU has AVX2
  T t_{}, h_{}, rtol_{}, atol_{}, err_{};
  T x_[N]{}, f_[N]{}, x_old_[N]{}, stage_[N]{}, x_new_[N]{};
  T k_[kStagesKept][N]{};  // the trial step's stages; k_[0] = f at its start
  // DOP853: the continuous extension of the lane whose dense_ready is set (Dop853Dense).
  double dense_[7][N]{};
};

template <int N, int W, Method M>
void RunInLanes(std::span<const EpisodeJob> jobs, std::span<EpisodeResult> out,
                bool allow_avx2) {
  LaneIntegrator<N, W, M> integrator(allow_avx2);
  integrator.Run(jobs, out);
}

// The state layout of an episode (types.hpp).
int LayoutOf(const EpisodeSpec& spec) {
  if (!spec.thrusters.any()) return kStateSize;
  return spec.thrusters.HasDynamics() ? kActuatorStateSize : kSaturatedStateSize;
}

template <int N, Method M>
void RunLayoutInLanes(std::span<const EpisodeJob> jobs, std::span<EpisodeResult> out,
                      int width, bool allow_avx2) {
  switch (width) {
    case 1: return RunInLanes<N, 1, M>(jobs, out, allow_avx2);
    case 2: return RunInLanes<N, 2, M>(jobs, out, allow_avx2);
    case 4: return RunInLanes<N, 4, M>(jobs, out, allow_avx2);
    default: return RunInLanes<N, 8, M>(jobs, out, allow_avx2);
  }
}

template <int N>
void RunLayoutInLanes(std::span<const EpisodeJob> jobs, std::span<EpisodeResult> out,
                      Method method, int width, bool allow_avx2) {
  if (method == Method::kDop853) {
    RunLayoutInLanes<N, Method::kDop853>(jobs, out, width, allow_avx2);
  } else {
    RunLayoutInLanes<N, Method::kDormandPrince>(jobs, out, width, allow_avx2);
  }
}

template <int N, Method M>
EpisodeResult RunOne(const EpisodeSpec& spec, const EpisodeOptions& options) {
  const EpisodeJob job{&spec, options};
  EpisodeResult result;
  LaneIntegrator<N, 1, M> integrator;
  if (options.record_trajectory) {
    const ClosedLoop loop(spec);
    internal::Recorder<N> recorder(loop, options, spec.scenario.t_final_s, &result.trajectory);
    integrator.Run({&job, 1}, {&result, 1}, &recorder);
  } else {
    integrator.Run({&job, 1}, {&result, 1});
  }
  return result;
}

template <Method M>
EpisodeResult RunOne(const EpisodeSpec& spec, const EpisodeOptions& options) {
  switch (LayoutOf(spec)) {
    case kStateSize: return RunOne<kStateSize, M>(spec, options);
    case kSaturatedStateSize: return RunOne<kSaturatedStateSize, M>(spec, options);
    default: return RunOne<kActuatorStateSize, M>(spec, options);
  }
}

}  // namespace

bool RunsInLanes(const EpisodeSpec& spec, const EpisodeOptions& options) {
  return IsAdaptive(spec.integrator.kind) && !options.record_trajectory;
}

namespace internal {

EpisodeResult RunAdaptive(const EpisodeSpec& spec, const EpisodeOptions& options) {
  return MethodOf(spec) == Method::kDop853 ? RunOne<Method::kDop853>(spec, options)
                                           : RunOne<Method::kDormandPrince>(spec, options);
}

std::vector<EpisodeResult> RunEpisodesInLanes(std::span<const EpisodeJob> jobs, int width,
                                              bool allow_avx2) {
  std::vector<EpisodeResult> results(jobs.size());
  // Lanes hold episodes of one layout and one method: one pass per pair.
  for (int layout : {kStateSize, kSaturatedStateSize, kActuatorStateSize}) {
    for (Method method : {Method::kDormandPrince, Method::kDop853}) {
      std::vector<EpisodeJob> laned;
      std::vector<size_t> where;
      for (size_t i = 0; i < jobs.size(); ++i) {
        const EpisodeSpec& spec = *jobs[i].spec;
        if (RunsInLanes(spec, jobs[i].options) && LayoutOf(spec) == layout &&
            MethodOf(spec) == method) {
          laned.push_back(jobs[i]);
          where.push_back(i);
        }
      }
      if (laned.empty()) continue;
      std::vector<EpisodeResult> out(laned.size());
      if (layout == kStateSize) {
        RunLayoutInLanes<kStateSize>(laned, out, method, width, allow_avx2);
      } else if (layout == kSaturatedStateSize) {
        RunLayoutInLanes<kSaturatedStateSize>(laned, out, method, width, allow_avx2);
      } else {
        RunLayoutInLanes<kActuatorStateSize>(laned, out, method, width, allow_avx2);
      }
      for (size_t i = 0; i < laned.size(); ++i) results[where[i]] = std::move(out[i]);
    }
  }
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!RunsInLanes(*jobs[i].spec, jobs[i].options)) {
      results[i] = RunEpisode(*jobs[i].spec, jobs[i].options);
    }
  }
  return results;
}

}  // namespace internal

int EpisodeLanes() { return HasAvx2() ? kAvx2Width : 2; }

bool internal::HasAvx2Lanes() { return HasAvx2(); }

std::vector<EpisodeResult> RunEpisodes(std::span<const EpisodeJob> jobs) {
  return internal::RunEpisodesInLanes(jobs, EpisodeLanes());
}

}  // namespace dptune::sim
