#pragma once
/// A number as every JSON output of dptune writes it (best.json, metrics.json, `--json`).

#include <cmath>

#include <nlohmann/json.hpp>

namespace dptune {

/// v, or null when it is not finite (JSON has no infinity or NaN): how every output writes a cost.
inline nlohmann::json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace dptune
