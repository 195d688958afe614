#pragma once
/// Sea states of the paper's Table 4 as low-frequency disturbances b(t) (docs/sea-states.md):
/// the mean and slowly varying (second-order, "slow drift") wave forces from a JONSWAP spectrum,
/// plus constant current and wind forces. A sea state expands into one DisturbancePhase
/// (constant + sinusoids), so the episode loop integrates it like any other phase.

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "worker/sim/disturbance.hpp"
#include "worker/sim/types.hpp"

namespace dptune::sim {

/// One row of the paper's Table 4 and the significant wave height we use for it.
struct SeaStateCode {
  int code = 0;
  std::string_view description;
  double hs_min_m = 0.0;  ///< the band of observed wave heights in Table 4
  double hs_max_m = 0.0;  ///< +infinity for code 9 ("over 14 m")
  double hs_m = 0.0;      ///< representative H_s: the band's midpoint (code 9: 16 m, code 0: 0)
};

inline constexpr int kMaxSeaStateCode = 9;

/// The ten rows, codes 0..9 in order.
std::span<const SeaStateCode> SeaStateTable();

inline constexpr double kGravity = 9.81;  ///< [m/s^2]

/// Peak period of a fully developed sea of significant height hs_m [m]: omega_p = 0.4 sqrt(g/Hs)
/// (the Pierson-Moskowitz relation, Fossen 2011 Sec. 8.2), i.e. T_p ~ 5.0 sqrt(Hs) [s].
/// Precondition: hs_m > 0.
double PeakPeriodFromHs(double hs_m);

/// Mean wind speed [m/s] of a fully developed sea of height hs_m: Hs = 0.21 U^2 / g (PM, wind
/// at 19.4 m above the sea surface).
double WindSpeedFromHs(double hs_m);

/// The JONSWAP wave spectrum S(omega) [m^2 s/rad], one-sided, in the form
/// S = A_gamma * S_PM(omega; Hs, omega_p) * gamma^exp(-(omega - omega_p)^2 / (2 sigma^2 omega_p^2)),
/// sigma = 0.07 below the peak and 0.09 above it. A_gamma is computed by quadrature so that the
/// zeroth moment m0 = integral of S is Hs^2/16 (the definition Hs = 4 sqrt(m0)); it is close to the
/// usual fit 1 - 0.287 ln(gamma). Preconditions: hs_m > 0, tp_s > 0, gamma >= 1.
class JonswapSpectrum {
 public:
  JonswapSpectrum(double hs_m, double tp_s, double gamma);

  double operator()(double omega) const;
  double hs_m() const { return hs_m_; }
  double peak_frequency() const { return omega_p_; }  ///< [rad/s]
  double gamma() const { return gamma_; }
  double normaliser() const { return a_gamma_; }  ///< A_gamma
  double m0() const { return hs_m_ * hs_m_ / 16.0; }

 private:
  double hs_m_, omega_p_, gamma_, a_gamma_ = 1.0;
};

/// The spectrum of the slowly varying part of the squared wave envelope R^2(t) (Newman's
/// approximation with a constant drift coefficient): S_R2(mu) = 8 integral S(w) S(w + mu) dw
/// [m^4 s/rad] at the difference frequency mu >= 0. Its integral over mu is 4 m0^2 = (Hs^2/8)^2:
/// the slowly varying drift force has a standard deviation equal to its mean.
double SlowDriftSpectrum(const JonswapSpectrum& s, double mu);

/// Highest difference frequency the expansion keeps [rad/s]: omega_p / 2, so the slowly varying
/// part has periods of at least 2 T_p; the rest of S_R2 overlaps the wave-frequency band that the
/// paper assumes is filtered out (about 24 % of the variance for gamma = 3.3, docs/sea-states.md).
double SlowDriftCutoff(const JonswapSpectrum& s);

/// A sea state as configured. Directions are earth-frame angles of the direction the waves travel,
/// the current flows and the wind blows towards [rad].
struct SeaStateParams {
  int code = 0;                          ///< 0..9, paper Table 4
  std::optional<double> hs_m;            ///< overrides the code's H_s [m]
  std::optional<double> tp_s;            ///< overrides PeakPeriodFromHs [s]
  double gamma = 3.3;                    ///< JONSWAP peak enhancement
  double wave_direction_rad = 0.0;
  double current_speed_mps = 0.0;
  double current_direction_rad = 0.0;
  std::optional<double> wind_speed_mps;      ///< default WindSpeedFromHs(H_s)
  std::optional<double> wind_direction_rad;  ///< default: the wave direction
  int components = 32;                   ///< sinusoids of the slowly varying part
  uint64_t seed = 1;                     ///< random frequencies and phases
};

/// The values a SeaStateParams stands for, after the table and the default relations.
struct ResolvedSeaState {
  double hs_m = 0.0;
  double tp_s = 0.0;  ///< 0 when hs_m = 0
  double gamma = 3.3;
  double wind_speed_mps = 0.0;
  double wind_direction_rad = 0.0;
};
/// Precondition: params validated (code in 0..9, finite non-negative values).
ResolvedSeaState Resolve(const SeaStateParams& params);

/// The scaling from physical forces [N, N m] to the model's units, and the load coefficients.
/// Forces are divided by m g and moments by m g L, the "bis" normalisation of the paper's M and D
/// (Fossen's supply vessel: m = 6000 t, L = 76.2 m). Areas and coefficients are typical values for
/// a vessel of that size, not taken from the paper (docs/sea-states.md gives the reasoning).
struct EnvironmentScaling {
  double mass_kg = 6.0e6;
  double length_m = 76.2;
  double water_density = 1025.0;  ///< [kg/m^3]
  double air_density = 1.226;     ///< [kg/m^3]
  // Current: F = 1/2 rho_w V^2 (cx A_front cos b, cy A_side sin b, cn A_side L sin 2b).
  double current_front_area_m2 = 110.0;  ///< ~ beam 18.3 m x draught 6 m
  double current_side_area_m2 = 457.0;   ///< ~ length 76.2 m x draught 6 m
  Vec3 current_coefficients{0.5, 0.9, 0.05};
  // Wind: F = 1/2 rho_a V^2 (cx A_front cos b, cy A_side sin b, cn A_side L sin 2b).
  double wind_front_area_m2 = 250.0;
  double wind_side_area_m2 = 750.0;
  Vec3 wind_coefficients{0.7, 0.9, 0.1};
  // Wave drift: F = R^2 * 1/2 rho_w g (cx B cos b, cy L sin b, cn L^2 sin 2b), R^2 the squared
  // wave envelope (mean Hs^2/8).
  double drift_beam_m = 18.3;
  Vec3 drift_coefficients{0.3, 0.5, 0.02};

  /// An SI config's force unit F [N] (UnitSystem): loads are divided by F and moments by F x 1 m.
  /// 0: the scaled units of the paper's model, m g and m g L.
  double si_force_unit_n = 0.0;

  double force_unit() const { return si_force_unit_n > 0.0 ? si_force_unit_n : mass_kg * kGravity; }
  double moment_unit() const {
    return si_force_unit_n > 0.0 ? si_force_unit_n : mass_kg * kGravity * length_m;
  }
};

/// The constant parts in the model's units, earth frame, for a vessel holding heading_rad.
struct SeaStateMeans {
  Vec3 wave = Vec3::Zero();     ///< mean wave drift
  Vec3 current = Vec3::Zero();
  Vec3 wind = Vec3::Zero();
  Vec3 total() const { return wave + current + wind; }
};
SeaStateMeans SeaStateMeanForces(const SeaStateParams& params, double heading_rad,
                                 const EnvironmentScaling& scaling = {});

/// Expands a sea state into a phase starting at start_time_s: constant = the means, sinusoids =
/// the slowly varying wave drift, sum over i of a_i sin(mu_i t + phi_i) times the per-axis drift
/// coefficient, a_i = sqrt(2 S_R2(mu_i) d_mu), mu_i uniform in the i-th of `components` bins of
/// (0, SlowDriftCutoff], phi_i uniform in [0, 2 pi). The random numbers come from a local
/// mt19937_64 seeded from (params.seed, stream): the same inputs give the same bits; `stream`
/// (e.g. the phase index) keeps phases with the same seed independent.
/// Precondition: params validated. The heading is the set-point heading (the loads are computed
/// for the vessel on station and held fixed in the earth frame, as b is in the paper's model).
DisturbancePhase ExpandSeaState(const SeaStateParams& params, double heading_rad,
                                double start_time_s, uint64_t stream = 0,
                                const EnvironmentScaling& scaling = {});

}  // namespace dptune::sim
