#include "worker/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "common/check.hpp"

namespace dptune::sim {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// First time the normalised response u = (y - y0) / change reaches `level`, interpolated.
double FirstCrossing(std::span<const double> t, std::span<const double> y, double y0,
                     double change, double level) {
  for (size_t i = 0; i < y.size(); ++i) {
    const double u = (y[i] - y0) / change;
    if (u >= level) {
      if (i == 0) return t[0];
      const double u_prev = (y[i - 1] - y0) / change;
      return t[i - 1] + (level - u_prev) / (u - u_prev) * (t[i] - t[i - 1]);
    }
  }
  return kNaN;
}

}  // namespace

StepInfo ComputeStepInfo(std::span<const double> t, std::span<const double> y,
                         const StepInfoOptions& options) {
  DPTUNE_CHECK(t.size() == y.size() && t.size() >= 2);
  StepInfo info;
  info.initial_value = y.front();
  info.final_value = y.back();
  const double change = info.final_value - info.initial_value;
  const double magnitude = std::abs(change);
  if (!(magnitude > 0.0) || !std::isfinite(change)) {
    info.rise_time_s = info.settling_time_s = info.overshoot_pct = info.undershoot_pct = kNaN;
    return info;
  }

  const double t_low = FirstCrossing(t, y, info.initial_value, change, options.rise_low);
  const double t_high = FirstCrossing(t, y, info.initial_value, change, options.rise_high);
  info.rise_time_s = t_high - t_low;  // NaN propagates when a level is never reached

  // Settling: the last sample outside the band, then the interpolated exit from it.
  const double band = options.settling_fraction * magnitude;
  size_t last_out = y.size();
  for (size_t i = y.size(); i-- > 0;) {
    if (std::abs(y[i] - info.final_value) > band) {
      last_out = i;
      break;
    }
  }
  if (last_out == y.size()) {
    info.settling_time_s = 0.0;
  } else if (last_out + 1 == y.size()) {
    info.settling_time_s = kNaN;
  } else {
    const double side = y[last_out] > info.final_value ? 1.0 : -1.0;
    const double edge = info.final_value + side * band;
    const double y_a = y[last_out], y_b = y[last_out + 1];
    info.settling_time_s =
        t[last_out] + (edge - y_a) / (y_b - y_a) * (t[last_out + 1] - t[last_out]) - t[0];
  }

  const auto [min_it, max_it] = std::minmax_element(y.begin(), y.end());
  const double y_min = *min_it, y_max = *max_it;
  if (change > 0.0) {
    info.overshoot_pct = 100.0 * std::max(0.0, (y_max - info.final_value) / magnitude);
    info.undershoot_pct = 100.0 * std::max(0.0, (info.initial_value - y_min) / magnitude);
  } else {
    info.overshoot_pct = 100.0 * std::max(0.0, (info.final_value - y_min) / magnitude);
    info.undershoot_pct = 100.0 * std::max(0.0, (y_max - info.initial_value) / magnitude);
  }
  return info;
}

Footprint ComputeFootprint(std::span<const double> t, std::span<const double> x,
                           std::span<const double> y, std::span<const double> psi,
                           const double setpoint[3], double from_s) {
  DPTUNE_CHECK(!t.empty() && x.size() == t.size() && y.size() == t.size() &&
               psi.size() == t.size());
  size_t first = static_cast<size_t>(std::lower_bound(t.begin(), t.end(), from_s) - t.begin());
  first = std::min(first, t.size() - 1);
  Footprint f;
  f.from_s = t[first];
  std::vector<double> errors;
  errors.reserve(t.size() - first);
  double heading_sum = 0.0;
  for (size_t i = first; i < t.size(); ++i) {
    const double e = std::hypot(x[i] - setpoint[0], y[i] - setpoint[1]);
    const double h = std::abs(std::remainder(psi[i] - setpoint[2], 2.0 * M_PI));
    errors.push_back(e);
    f.max_position_error = std::max(f.max_position_error, e);
    f.max_heading_error = std::max(f.max_heading_error, h);
    f.mean_position_error += e;
    heading_sum += h;
  }
  f.samples = static_cast<int64_t>(errors.size());
  f.mean_position_error /= static_cast<double>(errors.size());
  f.mean_heading_error = heading_sum / static_cast<double>(errors.size());
  // The nearest-rank 95th percentile: the smallest e that at least 95 % of the samples do not
  // exceed.
  const size_t rank = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(errors.size())));
  std::nth_element(errors.begin(), errors.begin() + static_cast<long>(rank - 1), errors.end());
  f.radius95 = errors[rank - 1];
  return f;
}

StepResponse ComputeStepResponse(std::span<const double> t,
                                 const std::array<std::vector<double>, 3>& q,
                                 const double setpoint[3]) {
  StepResponse r;
  double settled_s = 0.0;
  bool settles = true;
  for (int axis = 0; axis < 3; ++axis) {
    StepInfo& s = r.axes[axis];
    s = ComputeStepInfo(t, q[axis]);
    const double min_step = axis < 2 ? kMinStepPosition : kMinStepHeading;
    r.step[axis] = std::abs(q[axis].front() - setpoint[axis]) >= min_step;
    if (!r.step[axis]) {
      s.rise_time_s = s.settling_time_s = s.overshoot_pct = s.undershoot_pct = kNaN;
    } else if (std::isfinite(s.settling_time_s)) {
      settled_s = std::max(settled_s, s.settling_time_s);
    } else {
      settles = false;
    }
  }
  if (settles) r.footprint = ComputeFootprint(t, q[0], q[1], q[2], setpoint, t.front() + settled_s);
  return r;
}

}  // namespace dptune::sim
