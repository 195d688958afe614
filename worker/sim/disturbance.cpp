#include "worker/sim/disturbance.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace dptune::sim {

int Disturbance::PhaseAt(double t) const {
  int index = 0;
  for (int i = 0; i < static_cast<int>(phases.size()); ++i) {
    if (phases[i].start_time_s <= t) index = i;
  }
  return index;
}

Vec3 Disturbance::EvaluateDirect(const DisturbancePhase& phase, double t) {
  Vec3 b = phase.constant;
  for (const Sinusoid& s : phase.sinusoids) {
    b[s.axis] += s.amplitude * std::sin(2.0 * std::numbers::pi * s.frequency_hz * t + s.phase_rad);
  }
  return b;
}

Vec3 Disturbance::At(double t) const {
  if (phases.empty()) return Vec3::Zero();
  return Evaluate(phases[PhaseAt(t)], t);
}

std::optional<SampledSinusoids> SampledSinusoids::Build(const DisturbancePhase& phase, double t0,
                                                        double t1, double relative_tolerance,
                                                        double max_work, int64_t max_intervals) {
  if (phase.sinusoids.empty() || !(t1 > t0)) return std::nullopt;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  Vec3 amplitude_sum = Vec3::Zero(), fourth_moment = Vec3::Zero();
  for (const Sinusoid& s : phase.sinusoids) {
    const double w = kTwoPi * s.frequency_hz;
    amplitude_sum[s.axis] += std::abs(s.amplitude);
    fourth_moment[s.axis] += std::abs(s.amplitude) * w * w * w * w;
  }
  // The largest step that meets the bound on every axis.
  double step = t1 - t0;
  for (int axis = 0; axis < 3; ++axis) {
    if (fourth_moment[axis] > 0.0) {
      step = std::min(step, std::pow(384.0 * relative_tolerance * amplitude_sum[axis] /
                                         fourth_moment[axis],
                                     0.25));
    }
  }
  const double wanted = std::ceil((t1 - t0) / step);
  if (!(wanted <= static_cast<double>(std::min(max_intervals, kMaxIntervals)))) {
    return std::nullopt;
  }
  SampledSinusoids table;
  table.t0_ = t0;
  table.t1_ = t1;
  table.intervals_ = std::max<int64_t>(1, static_cast<int64_t>(wanted));
  table.step_ = (t1 - t0) / static_cast<double>(table.intervals_);
  table.inverse_step_ = 1.0 / table.step_;
  const double h4 = table.step_ * table.step_ * table.step_ * table.step_;
  table.error_bound_ = fourth_moment * (h4 / 384.0);
  const int64_t nodes = table.intervals_ + 1;
  // Components of one frequency and phase on several axes (a sea state's drift on x, y and psi)
  // share one phasor.
  struct Group {
    double w = 0.0, phase = 0.0;
    Vec3 amplitude = Vec3::Zero();
  };
  std::vector<Group> groups;
  for (const Sinusoid& s : phase.sinusoids) {
    if (groups.empty() || groups.back().w != kTwoPi * s.frequency_hz ||
        groups.back().phase != s.phase_rad) {
      groups.push_back({kTwoPi * s.frequency_hz, s.phase_rad, Vec3::Zero()});
    }
    groups.back().amplitude[s.axis] += s.amplitude;
  }
  table.work_ = static_cast<double>(nodes) * static_cast<double>(groups.size());
  if (table.work_ > max_work) return std::nullopt;
  table.nodes_.assign(static_cast<size_t>(6 * nodes), 0.0);
  // Each phasor z_k = exp(i (w t_k + phi)) advances by exp(i w h) per node; every 64 nodes it is
  // recomputed directly, so rounding cannot accumulate.
  constexpr int64_t kReanchor = 64;
  for (const Group& g : groups) {
    const std::complex<double> advance = std::polar(1.0, g.w * table.step_);
    const Vec3 value = g.amplitude, slope = g.amplitude * (g.w * table.step_);
    std::complex<double> z;
    for (int64_t k = 0; k < nodes; ++k) {
      if (k % kReanchor == 0) {
        z = std::polar(1.0, g.w * (t0 + static_cast<double>(k) * table.step_) + g.phase);
      }
      double* node = table.nodes_.data() + 6 * k;
      for (int axis = 0; axis < 3; ++axis) {
        node[axis] += value[axis] * z.imag();      // a sin(w t + phi)
        node[3 + axis] += slope[axis] * z.real();  // h a w cos(w t + phi)
      }
      z *= advance;
    }
  }
  return table;
}

void Disturbance::Sample(double t_final, double relative_tolerance) {
  // Budgets over all phases: a config of many phases can take neither the memory nor the time.
  int64_t intervals = 0;
  double work_left = SampledSinusoids::kMaxWork;
  for (size_t i = 0; i < phases.size(); ++i) {
    DisturbancePhase& phase = phases[i];
    phase.sampled = nullptr;
    const double t0 = phase.start_time_s;
    const double t1 =
        i + 1 < phases.size() ? std::min(t_final, phases[i + 1].start_time_s) : t_final;
    auto table = SampledSinusoids::Build(phase, t0, t1, relative_tolerance, work_left,
                                         kMaxSampledIntervals - intervals);
    if (!table) continue;
    intervals += table->intervals();
    work_left -= table->work();
    phase.sampled = std::make_shared<const SampledSinusoids>(std::move(*table));
  }
}

}  // namespace dptune::sim
