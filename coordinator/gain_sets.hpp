#pragma once
/// Gain sets from outside a tuning run (`dptune evaluate`, the Python module's dptune.evaluate):
/// read against the run's search space, checked, and scored exactly as the run scores a
/// candidate (ScoreCandidates over a LocalEvaluator, no pruning).

#include <limits>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/status.hpp"
#include "config/run_setup.hpp"
#include "coordinator/scoring.hpp"

namespace dptune {

/// A gain set as JSON: an object naming every free gain of the search space
/// ({"kq1": 1.5, "kq2": 2, "kq3": 0.3}), or an array of their values in the search space's order.
/// Returns the values in search order; errors say what is wrong in the input's own terms.
Expected<std::vector<double>> GainSetFromJson(const RunSetup& setup, const nlohmann::json& j);

/// One input line of `dptune evaluate`: a gain set as above, or {"gains": <gain set>, "bound": b,
/// "id": any} where both other keys are optional. bound (a number, default +inf): the episode may
/// stop once the cost is sure to exceed b (exact pruning: the answer is then "pruned" with a
/// lower bound > b, so that `cost <= b` is decided exactly as without it). id (a string of at most
/// 256 characters, or a number) is echoed back.
struct GainSetRequest {
  std::vector<double> values;
  double bound = std::numeric_limits<double>::infinity();
  nlohmann::json id;  ///< null when not given
};
Expected<GainSetRequest> GainSetRequestFromJson(const RunSetup& setup, const nlohmann::json& j);

/// A cost bound is usable: not NaN, and the run has one objective (a multi-objective score has no
/// single cost to bound).
Status CheckCostBound(const RunSetup& setup, double bound);

/// The values (search order) make a controller the simulator takes: finite and > 0 where
/// ValidateGains wants them so. They may lie outside the search box: the box bounds the search,
/// not the physics.
Status CheckGainSet(const RunSetup& setup, std::span<const double> values);

/// One scored gain set, as `dptune evaluate` prints it: {"cost": the run's cost (first objective,
/// aggregated over the cases), "status": "ok" or the first failed case's status,
/// "objectives": {name: value} (multi-objective configs), "cases": {name: cost} (configs with
/// several cases)}. Non-finite values are null (a diverged episode's cost).
nlohmann::json ScoreToJson(const RunSetup& setup, const ScoredCandidate& scored);

}  // namespace dptune
