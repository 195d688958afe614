#pragma once
/// One episode with its step metrics and its outputs (the JSON of `dptune simulate --json`,
/// trajectory.csv), shared by `simulate`, `run` and `coordinator`.

#include <array>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/json_number.hpp"
#include "common/status.hpp"
#include "worker/sim/episode.hpp"
#include "worker/sim/metrics.hpp"

namespace dptune {

struct EpisodeSummary {
  sim::EpisodeSpec spec;
  sim::EpisodeResult result;          ///< with the trajectory on the 0.01 s grid
  std::array<sim::StepInfo, 3> axes;  ///< q1, q2, q3
  /// Whether the axis makes a step (initial error >= sim::kMinStepPosition / kMinStepHeading);
  /// the step metrics of an axis that does not are NaN (shown n/a).
  std::array<bool, 3> step{true, true, true};
  /// After every stepping axis has settled (from the longest settling time; from t0 when no axis
  /// steps); empty when a stepping axis never settles or there is no trajectory.
  std::optional<sim::Footprint> footprint;
  /// The measures of spec.constraints as a constrained candidate's episode is measured
  /// (MeasureCandidateConstraints: the values the search saw); empty without constraints or when
  /// the episode did not run to its end.
  std::vector<sim::ConstraintValue> constraints;
};

/// The constraint measures as outputs show them: [{"kind", "axis" (x, y, psi; not for the
/// footprint), "max", "value", "violation", "binds" (violated or within 1 % of max)}].
nlohmann::json ConstraintsToJson(const std::vector<sim::Constraint>& constraints,
                                 const std::vector<sim::ConstraintValue>& values);

/// Runs the episode with a recorded trajectory and computes the step metrics of q1..q3.
EpisodeSummary SimulateWithMetrics(const sim::EpisodeSpec& spec);

/// The metrics object: status, ise, iae, itae, effort, steps, rhs_evaluations, axes{q1,q2,q3}
/// with rise_time_s, settling_time_s, overshoot_pct, undershoot_pct, final_value (NaN -> null),
/// thrusters{limited, max_force, max_rate, time_constant_s, saturated_time_s, rate_limited_time_s}
/// (per axis; null limit = unlimited), plus the controller and gains used. axes.qN.step says
/// whether the axis makes a step; footprint {from_s, mean/max_position_error_m, radius95_m,
/// mean/max_heading_error_rad, samples} or null (a stepping axis never settled); setpoint and
/// phase_starts_s (the disturbance's phases) of the episode's scenario; units (UnitsJson);
/// with constraints, "constraints": {"feasible", "violation", "measures": ConstraintsToJson}. Forces,
/// limits and effort are in the config's units (SI: N, N m), as the trajectory.
nlohmann::json SummaryToJson(const EpisodeSummary& summary);

/// A readable multi-line summary for terminals.
std::string SummaryToText(const EpisodeSummary& summary);

/// trajectory.csv: t, q1..q3, p1..p3, tau1..tau3 (applied), z3_1..z3_3 with a header, then
/// tau_cmd1..tau_cmd3 (the controller's output) when thruster limits are configured, then
/// b1..b3 (the disturbance, earth frame) when the trajectory holds it.
Status WriteTrajectoryCsv(const std::string& path, const sim::Trajectory& trajectory);

/// The unit of every column WriteTrajectoryCsv may write (metrics.json "trajectory_units"; the
/// header keeps its plain names, which scripts read): t "s", q1/q2 "m", q3 "rad"; forces in the
/// model's scaled units (docs/sea-states.md, "Units"): "m*g" for the surge and sway force,
/// "m*g*L" for the yaw moment; p in those times s; z3 (Eq. 7) "C*m*s" / "C*rad*s", C the
/// potential's gain (Eq. 13). An SI config's: N and N*m, p and z3 in N*s and N*m*s.
nlohmann::json TrajectoryUnitsJson(const sim::UnitSystem& units = {});

/// The `units` object of SummaryToJson: the unit system ("SI" or "scaled") and the unit of
/// lengths, angles, times, forces, moments, effort, ISE/IAE/ITAE (their x and y parts; the heading
/// part has rad for m) and gains; force_unit_n for SI (the model's internal force unit).
nlohmann::json UnitsJson(const sim::UnitSystem& units);

/// Every `every`-th sample of `in` (the first included), every column; every >= 1.
sim::Trajectory EverySample(const sim::Trajectory& in, size_t every);

}  // namespace dptune
