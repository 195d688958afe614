#pragma once
/// Step-response metrics with MATLAB stepinfo semantics (initial value y(t0) and final value
/// y(t_end) given by the data, 10 %-90 % rise time, 2 % settling band, linear interpolation of
/// crossings between samples).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dptune::sim {

struct StepInfo {
  double initial_value = 0.0;
  double final_value = 0.0;
  /// Time from the first crossing of 10 % of the change to the first crossing of 90 % [s].
  /// NaN when the change is zero or a level is never reached.
  double rise_time_s = 0.0;
  /// Time after t0 of the last exit from the band |y - final| <= 2 % |final - initial| [s]; 0 if
  /// the response never leaves it; NaN if the change is zero.
  double settling_time_s = 0.0;
  /// Peak beyond the final value in the direction of the change, % of |final - initial|.
  double overshoot_pct = 0.0;
  /// Peak beyond the initial value against the direction of the change, % of |final - initial|.
  double undershoot_pct = 0.0;
};

struct StepInfoOptions {
  double rise_low = 0.1;
  double rise_high = 0.9;
  double settling_fraction = 0.02;
};

/// Precondition: t and y have the same size >= 2 and t increases.
StepInfo ComputeStepInfo(std::span<const double> t, std::span<const double> y,
                         const StepInfoOptions& options = {});

/// An axis whose initial error |y(t0) - set-point| is below this makes no step, and step metrics
/// of it mean nothing (station keeping: a disturbance's 0.05 m excursion read as a 5000 %
/// overshoot of a 0.001 m "step"). In the model's units: 0.1 m for q1, q2 and 0.01 rad (0.57 deg)
/// for the heading q3.
inline constexpr double kMinStepPosition = 0.1;
inline constexpr double kMinStepHeading = 0.01;

/// The DP footprint: how closely the vessel holds its set-point once it has settled, over the
/// samples from `from_s` on (a uniform grid, so sample means are time means). Horizontal error
/// e = |(x, y) - (x_d, y_d)|; heading error |psi - psi_d| wrapped to [0, pi].
struct Footprint {
  double from_s = 0.0;
  double mean_position_error = 0.0;
  double max_position_error = 0.0;
  double radius95 = 0.0;  ///< the 95th percentile of e: the radius of the circle holding 95 %
  double mean_heading_error = 0.0;
  double max_heading_error = 0.0;
  int64_t samples = 0;
};

/// Over the samples with t >= from_s (at least one: the last). Precondition: t, x, y, psi of
/// the same size >= 1.
Footprint ComputeFootprint(std::span<const double> t, std::span<const double> x,
                           std::span<const double> y, std::span<const double> psi,
                           const double setpoint[3], double from_s);

/// A recorded episode's step response, as every output reports it: each axis's step metrics, NaN
/// for an axis that makes no step (its initial error below kMinStepPosition / kMinStepHeading),
/// and the footprint from the last stepping axis's settling on (from t0 when none steps); no
/// footprint when a stepping axis never settles.
struct StepResponse {
  std::array<StepInfo, 3> axes;
  std::array<bool, 3> step{true, true, true};
  std::optional<Footprint> footprint;
};

/// Precondition: t and q[0..2] of the same size >= 2.
StepResponse ComputeStepResponse(std::span<const double> t,
                                 const std::array<std::vector<double>, 3>& q,
                                 const double setpoint[3]);

}  // namespace dptune::sim
