#pragma once
/// Earth-frame environmental disturbance b(t) (paper Eq. 1/4 and Section 5.3): a piecewise
/// definition whose phases start at given times (step changes), each a constant plus a sum of
/// low-frequency sinusoids.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "worker/sim/types.hpp"

namespace dptune::sim {

/// amplitude * sin(2 pi frequency_hz t + phase_rad) on one axis (0 = x, 1 = y, 2 = psi).
struct Sinusoid {
  int axis = 0;
  double amplitude = 0.0;
  double frequency_hz = 0.0;
  double phase_rad = 0.0;
};

struct DisturbancePhase;

/// The sum of a phase's sinusoids on a uniform grid over [t0, t1], as a cubic Hermite spline
/// through the exact values and exact derivatives at the nodes: one look-up and a cubic instead
/// of a sine per component (a sea state has 3 x 32). The grid step h is the largest with
///   h^4 / 384 * sum_i |a_i| w_i^4 <= relative_tolerance * sum_i |a_i|   on every axis
/// (the cubic Hermite error bound |f - p| <= h^4 / 384 max |f^(4)|, w_i = 2 pi f_i), so the error
/// is below relative_tolerance times the largest value the sum can reach. The nodes are computed
/// by rotating each component's phasor from node to node, re-anchored with a direct sin/cos
/// every 64 nodes (rounding stays ~1e-15 of the amplitude).
class SampledSinusoids {
 public:
  /// Largest table: 2^18 intervals (12 MB), and at most 2^25 phasor steps to build it (~0.1 s:
  /// intervals x distinct (frequency, phase) pairs). A phase that needs more is evaluated
  /// directly (exact, slower).
  static constexpr int64_t kMaxIntervals = int64_t{1} << 18;
  static constexpr double kMaxWork = 33554432.0;
  static constexpr double kDefaultRelativeTolerance = 1e-11;

  /// nullopt when the phase has no sinusoids, t1 <= t0, or the bound needs more than
  /// max_intervals (at most kMaxIntervals) intervals or max_work phasor steps; decided before
  /// anything is allocated or computed. Preconditions: finite t0, t1, amplitudes and frequencies.
  static std::optional<SampledSinusoids> Build(
      const DisturbancePhase& phase, double t0, double t1,
      double relative_tolerance = kDefaultRelativeTolerance, double max_work = kMaxWork,
      int64_t max_intervals = kMaxIntervals);

  bool Covers(double t) const { return t >= t0_ && t <= t1_; }
  /// The interpolated sum at t. Precondition: Covers(t).
  Vec3 At(double t) const {
    double s;
    const double* a = Locate(t, s);
    const double* b = a + 6;
    const double s2 = s * s, r = 1.0 - s;
    const double r2 = r * r;
    const double h00 = (1.0 + 2.0 * s) * r2, h10 = s * r2, h01 = s2 * (3.0 - 2.0 * s),
                 h11 = -s2 * r;
    return {h00 * a[0] + h10 * a[3] + h01 * b[0] + h11 * b[3],
            h00 * a[1] + h10 * a[4] + h01 * b[1] + h11 * b[4],
            h00 * a[2] + h10 * a[5] + h01 * b[2] + h11 * b[5]};
  }
  /// The interval At(t) interpolates on: its first node's 6 numbers (value[3], h * derivative[3];
  /// the next node's follow) and, in s, where t lies in it (0..1). Precondition: Covers(t).
  const double* Locate(double t, double& s) const {
    const double u = (t - t0_) * inverse_step_;
    return Node(u, s);
  }
  /// Locate's second half, from u = (t - t0) * inverse_step: for the lanes' form of At
  /// (closed_loop_lanes.hpp), which computes u in the lanes and must do At's arithmetic.
  const double* Node(double u, double& s) const {
    int64_t k = static_cast<int64_t>(u);
    if (k >= intervals_) k = intervals_ - 1;
    s = u - static_cast<double>(k);
    return nodes_.data() + 6 * k;
  }
  double t0() const { return t0_; }
  double t1() const { return t1_; }
  double inverse_step() const { return inverse_step_; }
  double step() const { return step_; }
  int64_t intervals() const { return intervals_; }
  /// Phasor steps it took to build (nodes x distinct (frequency, phase) pairs).
  double work() const { return work_; }
  /// The a-priori bound h^4 / 384 * sum_i |a_i| w_i^4, per axis.
  const Vec3& error_bound() const { return error_bound_; }

 private:
  SampledSinusoids() = default;
  double t0_ = 0.0, t1_ = 0.0, step_ = 0.0, inverse_step_ = 0.0;
  int64_t intervals_ = 0;
  double work_ = 0.0;
  Vec3 error_bound_ = Vec3::Zero();
  std::vector<double> nodes_;  // 6 per node
};

struct DisturbancePhase {
  double start_time_s = 0.0;
  Vec3 constant = Vec3::Zero();
  std::vector<Sinusoid> sinusoids;
  /// The sinusoids as a table (Disturbance::Sample); shared by every copy of the spec, so it is
  /// built once per scenario, not per episode. Null: evaluated directly.
  std::shared_ptr<const SampledSinusoids> sampled;
};

/// No phases = no disturbance. Phases are sorted by start time, the first starts at 0.
struct Disturbance {
  std::vector<DisturbancePhase> phases;

  bool empty() const { return phases.empty(); }
  /// Index of the phase active at time t (the last one with start <= t); 0 when t < first start.
  int PhaseAt(double t) const;
  /// b(t) of one phase (no phase lookup: the episode loop integrates phase by phase, so the
  /// right-hand side never straddles a step change): from the table where there is one and it
  /// covers t, else the direct sum.
  static Vec3 Evaluate(const DisturbancePhase& phase, double t) {
    if (phase.sampled != nullptr && phase.sampled->Covers(t)) {
      return phase.constant + phase.sampled->At(t);
    }
    return EvaluateDirect(phase, t);
  }
  /// b(t) of one phase as the sum of its sinusoids (one sin per component).
  static Vec3 EvaluateDirect(const DisturbancePhase& phase, double t);
  /// Most intervals of all phases' tables together (48 MB), and kMaxWork phasor steps to build
  /// them all; phases beyond either are evaluated directly.
  static constexpr int64_t kMaxSampledIntervals = int64_t{1} << 20;
  /// Builds every phase's table over the time it is active up to t_final (phase i: from its
  /// start to the next phase's start). Phase boundaries stay exact: each table ends there.
  void Sample(double t_final,
              double relative_tolerance = SampledSinusoids::kDefaultRelativeTolerance);
  /// b(t) with the phase lookup, for outputs and tests.
  Vec3 At(double t) const;
};

}  // namespace dptune::sim
