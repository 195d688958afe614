#include "worker/sim/constraints.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "worker/sim/episode.hpp"
#include "worker/sim/metrics.hpp"

namespace dptune::sim {

const char* ToString(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::kThrusterUsage: return "thruster_usage";
    case ConstraintKind::kTimeSaturated: return "saturated_time";
    case ConstraintKind::kSettlingTime: return "settling_time";
    case ConstraintKind::kFootprint: return "footprint";
  }
  return "?";
}

std::vector<ConstraintValue> MeasureConstraints(const EpisodeSpec& spec,
                                                const EpisodeResult& result) {
  const Trajectory& tr = result.trajectory;
  const double t_final = spec.scenario.t_final_s;
  const std::array<std::vector<double>, 3> q = Positions(tr);
  const double setpoint[3] = {spec.scenario.setpoint[0], spec.scenario.setpoint[1],
                              spec.scenario.setpoint[2]};
  // The step response as the results report it; settling per axis: no step 0, never t_final.
  std::optional<StepResponse> response;
  if (tr.t.size() >= 2) response = ComputeStepResponse(tr.t, q, setpoint);
  std::array<double, 3> settling{0.0, 0.0, 0.0};
  for (int axis = 0; axis < 3 && response; ++axis) {
    if (!response->step[axis]) continue;
    const double s = response->axes[axis].settling_time_s;
    settling[axis] = std::isfinite(s) ? s : t_final;
  }
  std::vector<ConstraintValue> out;
  out.reserve(spec.constraints.size());
  for (const Constraint& c : spec.constraints) {
    double value = 0.0;
    switch (c.kind) {
      case ConstraintKind::kThrusterUsage: {
        double peak = 0.0;
        for (const Vec3& tau : tr.tau_commanded) peak = std::max(peak, std::abs(tau[c.axis]));
        value = peak / spec.thrusters.max_force[c.axis];
        break;
      }
      case ConstraintKind::kTimeSaturated:
        value = result.saturated_time_s[c.axis];
        break;
      case ConstraintKind::kSettlingTime:
        value = settling[c.axis];
        break;
      case ConstraintKind::kFootprint:
        if (response && response->footprint) {
          value = response->footprint->radius95;
        } else if (!tr.t.empty()) {
          value = ComputeFootprint(tr.t, q[0], q[1], q[2], setpoint, 0.5 * t_final).radius95;
        }
        break;
    }
    out.push_back({value, std::max(0.0, value - c.max) / c.max});
  }
  return out;
}

double TotalViolation(std::span<const ConstraintValue> values) {
  double sum = 0.0;
  for (const ConstraintValue& v : values) sum += v.violation;
  return sum;
}

}  // namespace dptune::sim
