#include "coordinator/pso/options.hpp"

#include <cmath>
#include <cstddef>
#include <string>

#include "common/field_error.hpp"

namespace dptune::pso {
namespace {

// "search[1] (kq2)" or "search[1]" when no name is known.
std::string SearchLabel(std::size_t i, std::span<const std::string> names) {
  std::string label = "search[" + std::to_string(i) + "]";
  if (i < names.size() && !names[i].empty()) label += " (" + names[i] + ")";
  return label;
}

Status Bad(const std::string& field, const std::string& value, const std::string& rule) {
  return FieldError("optimizer." + field, value, rule);
}

}  // namespace

Status SwarmOptions::Validate(const Bounds& bounds, std::span<const std::string> names) const {
  // The search box.
  if (bounds.lower.size() != bounds.upper.size()) {
    return InvalidArgument("search: " + std::to_string(bounds.lower.size()) + " lower bounds but " +
                           std::to_string(bounds.upper.size()) + " upper bounds: must be equal");
  }
  if (bounds.lower.empty()) return InvalidArgument("search: no parameter: need at least 1");
  for (std::size_t i = 0; i < bounds.lower.size(); ++i) {
    const double lo = bounds.lower[i];
    const double hi = bounds.upper[i];
    const std::string label = SearchLabel(i, names);
    if (!std::isfinite(lo)) return FieldError(label + ".lower", lo, "must be finite");
    if (!std::isfinite(hi)) return FieldError(label + ".upper", hi, "must be finite");
    if (!(lo < hi)) return FieldError(label + ".lower", lo, "must be < upper = " + ExactNumber(hi));
  }

  // Swarm and velocity rule. The upper limits keep a typo from taking the machine (a swarm of
  // 1e9 particles aborted in allocation) while staying far beyond any useful setting.
  if (swarm_size < 2 || swarm_size > kMaxSwarmSize) {
    return Bad("swarm_size", std::to_string(swarm_size),
               "must be in [2, " + std::to_string(kMaxSwarmSize) + "]");
  }
  // |w| > 10 or c > 10 sends every particle to the bounds at once: a typo, not a setting.
  if (!(std::abs(inertia) <= kMaxWeight)) {
    return Bad("inertia", ExactNumber(inertia), "must be in [-10, 10] (the paper's 0.729)");
  }
  if (!(c1 >= 0.0 && c1 <= kMaxWeight)) {
    return Bad("c1", ExactNumber(c1), "must be in [0, 10] (the paper's 1.494)");
  }
  if (!(c2 >= 0.0 && c2 <= kMaxWeight)) {
    return Bad("c2", ExactNumber(c2), "must be in [0, 10] (the paper's 1.494)");
  }

  // Stopping rules.
  if (max_iterations < 1 || max_iterations > kMaxIterationCount) {
    return Bad("max_iterations", std::to_string(max_iterations),
               "must be in [1, " + std::to_string(kMaxIterationCount) + "]");
  }
  if (!(function_tolerance >= 0.0) || std::isinf(function_tolerance)) {
    return Bad("function_tolerance", ExactNumber(function_tolerance), "must be finite and >= 0");
  }
  if (max_stall_iterations < 1) {
    return Bad("max_stall_iterations", std::to_string(max_stall_iterations), "must be >= 1");
  }
  if (!(max_wall_time_s >= 0.0) || std::isinf(max_wall_time_s)) {
    return Bad("max_wall_time_s", ExactNumber(max_wall_time_s),
               "must be finite and >= 0 (0 = no limit)");
  }
  if (target_cost.has_value() && !std::isfinite(*target_cost)) {
    return Bad("target_cost", ExactNumber(*target_cost),
               "must be finite (leave it unset for none)");
  }

  // Initial points (MATLAB's InitialSwarmMatrix).
  if (initial_points.size() > static_cast<std::size_t>(swarm_size)) {
    return InvalidArgument(
        "optimizer.initial_point: " + std::to_string(initial_points.size()) +
        " points given: must be at most optimizer.swarm_size = " + std::to_string(swarm_size));
  }
  for (std::size_t p = 0; p < initial_points.size(); ++p) {
    const auto& point = initial_points[p];
    const std::string label = "optimizer.initial_point[" + std::to_string(p) + "]";
    if (point.size() != bounds.lower.size()) {
      return InvalidArgument(label + ": has " + std::to_string(point.size()) +
                             " values: must have one per search parameter (" +
                             std::to_string(bounds.lower.size()) + ")");
    }
    for (std::size_t i = 0; i < point.size(); ++i) {
      const double x = point[i];
      if (!(x >= bounds.lower[i] && x <= bounds.upper[i])) {
        return InvalidArgument(label + ".value[" + std::to_string(i) + "] = " + ExactNumber(x) +
                               ": must be inside " + SearchLabel(i, names) + " [" +
                               ExactNumber(bounds.lower[i]) + ", " + ExactNumber(bounds.upper[i]) +
                               "]");
      }
    }
  }

  // kMatlab parameters (checked whatever the variant, so a config is valid or not as a whole).
  if (!(min_neighbors_fraction > 0.0 && min_neighbors_fraction <= 1.0)) {
    return Bad("min_neighbors_fraction", ExactNumber(min_neighbors_fraction), "must be in (0, 1]");
  }
  if (!(std::abs(inertia_min) <= kMaxWeight)) {
    return Bad("inertia_min", ExactNumber(inertia_min), "must be in [-10, 10]");
  }
  if (!(std::abs(inertia_max) <= kMaxWeight)) {
    return Bad("inertia_max", ExactNumber(inertia_max), "must be in [-10, 10]");
  }
  if (!(inertia_min <= inertia_max)) {
    return Bad("inertia_min", ExactNumber(inertia_min),
               "must be <= optimizer.inertia_max = " + ExactNumber(inertia_max));
  }
  if (inertia_min < 0.0 && inertia_max > 0.0) {
    return Bad("inertia_min", ExactNumber(inertia_min),
               "must have the sign of optimizer.inertia_max = " + ExactNumber(inertia_max) +
                   " (MATLAB's InertiaRange may not mix signs)");
  }
  return Status::Ok();
}

}  // namespace dptune::pso
