#include "worker/sim/gains.hpp"

#include <algorithm>

#include "common/check.hpp"

namespace dptune::sim {

bool IsGainName(std::string_view name) {
  return std::find(kGainNames.begin(), kGainNames.end(), name) != kGainNames.end();
}

bool GainAffects(ControllerKind kind, std::string_view name) {
  return !(kind == ControllerKind::kOriginal && name.substr(0, 2) == "kq");
}

double* GainSlot(ControllerGains& gains, std::string_view name) {
  if (name.size() < 2) return nullptr;
  const char axis = name.back();
  if (axis < '1' || axis > '3') return nullptr;
  const int i = axis - '1';
  const std::string_view prefix = name.substr(0, name.size() - 1);
  if (prefix == "kq") return &gains.kq[i];
  if (prefix == "kp") return &gains.kp[i];
  if (prefix == "ki") return &gains.ki[i];
  if (prefix == "c") return &gains.c[i];
  return nullptr;
}

std::optional<double> GetGain(const ControllerGains& gains, std::string_view name) {
  double* slot = GainSlot(const_cast<ControllerGains&>(gains), name);
  if (slot == nullptr) return std::nullopt;
  return *slot;
}

void SetGains(ControllerGains& gains, std::span<const std::string> names,
              std::span<const double> values) {
  DPTUNE_CHECK(names.size() == values.size());
  for (size_t i = 0; i < names.size(); ++i) {
    double* slot = GainSlot(gains, names[i]);
    DPTUNE_CHECK(slot != nullptr);
    *slot = values[i];
  }
}

}  // namespace dptune::sim
