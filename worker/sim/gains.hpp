#pragma once
/// Names of the 12 tunable diagonal gains: kq1..kq3, kp1..kp3, ki1..ki3, c1..c3.

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "worker/sim/controller.hpp"

namespace dptune::sim {

inline constexpr std::array<std::string_view, 12> kGainNames = {
    "kq1", "kq2", "kq3", "kp1", "kp2", "kp3", "ki1", "ki2", "ki3", "c1", "c2", "c3"};

bool IsGainName(std::string_view name);
/// The gain's slot in `gains`, or nullptr for an unknown name.
double* GainSlot(ControllerGains& gains, std::string_view name);
std::optional<double> GetGain(const ControllerGains& gains, std::string_view name);

/// Whether the gain enters the control law of `kind`: the original controller has no K_q
/// (kq1..kq3 change nothing there).
bool GainAffects(ControllerKind kind, std::string_view name);

/// Sets names[i] = values[i]. Precondition: names are known and sizes match (validated at the edge).
void SetGains(ControllerGains& gains, std::span<const std::string> names,
              std::span<const double> values);

}  // namespace dptune::sim
