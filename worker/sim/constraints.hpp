#pragma once
/// Constraints on an episode (issue 16; docs/optimizer.md, "Constraints"): what an engineer
/// demands of a gain set besides a low cost. Each is a measure of the episode and a largest
/// allowed value; a candidate that exceeds one is infeasible, and the run ranks candidates by
/// Deb's feasibility rules (coordinator/scoring.hpp, SwarmCost).

#include <span>
#include <vector>

#include "worker/sim/types.hpp"

namespace dptune::sim {

struct EpisodeSpec;
struct EpisodeResult;

enum class ConstraintKind {
  /// Peak |tau_cmd_i| / max_force_i: how much of its thrusters' limit the controller asks for
  /// (1 = exactly the limit; above 1 it asks for more than they give).
  kThrusterUsage,
  kTimeSaturated,  ///< time axis i's command exceeded its force limit [s]
  kSettlingTime,   ///< 2 % settling time of q_i [s] (an axis that makes no step: 0)
  kFootprint,      ///< 95 % radius of the position error after settling [m]
};
const char* ToString(ConstraintKind kind);

/// One constraint on one axis: measure <= max (max > 0).
struct Constraint {
  ConstraintKind kind = ConstraintKind::kSettlingTime;
  int axis = 0;  ///< 0, 1, 2: surge/x, sway/y, yaw/psi (unused by kFootprint)
  double max = 0.0;
};

/// The grid a constrained episode's trajectory is sampled on for its measures (every measure
/// but the saturated time, which the episode integrates): 0.1 s, a tenth of the recording
/// `simulate` and the report use, so that a constrained episode costs little more than a plain
/// one. The same function measures the search's candidates and the results' best, so both see
/// the same values bit for bit.
inline constexpr double kConstraintSampleS = 0.1;

struct ConstraintValue {
  double value = 0.0;      ///< the measure
  double violation = 0.0;  ///< max(0, value - max) / max: 0 when satisfied
};

/// The measures of `result` (an episode of `spec` recorded on the kConstraintSampleS grid, run to
/// its end). Settling times are the results' (sim/metrics.hpp, MATLAB stepinfo: against the
/// episode's final value), the footprint is from the last axis's settling on; an axis that makes
/// no step has settling time 0. (A settling time stepinfo cannot give counts as the episode's
/// length and puts the footprint over its second half.)
std::vector<ConstraintValue> MeasureConstraints(const EpisodeSpec& spec,
                                                const EpisodeResult& result);

/// The sum of the violations: 0 = feasible.
double TotalViolation(std::span<const ConstraintValue> values);

}  // namespace dptune::sim
