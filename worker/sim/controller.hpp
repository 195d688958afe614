#pragma once
/// The dynamic IDA-PBC of the paper (Section 3) and the reconstruction of ref. [27]'s controller.
/// All functions are pure: (state, parameters) -> value. See docs/controllers.md for the derivation
/// and the typos found in the paper's Eqs. (14)-(18).

#include <optional>
#include <string>
#include <string_view>

#include "worker/sim/types.hpp"
#include "worker/sim/vessel.hpp"

namespace dptune::sim {

enum class ControllerKind {
  kModified,  ///< the paper's dynamic IDA-PBC, Eq. (10)-(11), damping K_q injected on z1
  kOriginal,  ///< RECONSTRUCTION of ref. [27]: the same integral IDA-PBC without damping on z1
};

const char* ToString(ControllerKind kind);

/// The kind ToString names ("modified", "original"); nullopt for any other word.
std::optional<ControllerKind> ControllerKindNamed(std::string_view name);

/// How every output names a controller: "modified (dynamic IDA-PBC)", "original
/// (reconstruction)"; with its source (metrics.json's controller_note, the text summary):
/// "modified (dynamic IDA-PBC, paper Eq. 10)", "original (reconstruction of ref. [27], see
/// docs/controllers.md)".
std::string ControllerTitle(ControllerKind kind, bool with_source = false);

/// What the title's brackets hold: "dynamic IDA-PBC" or "reconstruction", and with its source
/// "dynamic IDA-PBC, paper Eq. 10" or "reconstruction of ref. [27], see docs/controllers.md".
std::string ControllerDescription(ControllerKind kind, bool with_source = false);

/// Diagonals of the gain matrices (paper Remark 1, Eq. 24). All must be > 0 for the modified
/// controller (K_q is unused by the original one).
struct ControllerGains {
  Vec3 kq{1.0, 1.0, 1.0};
  Vec3 kp{1.5, 1.0, 0.3};
  Vec3 ki{0.05, 0.03, 0.06};
  Vec3 c{0.01, 0.01, 0.08};
};

struct ControllerParams {
  ControllerKind kind = ControllerKind::kModified;
  ControllerGains gains;
  /// The controller's estimate of the earth-frame disturbance b (the -T^T b term of Eq. 10).
  Vec3 disturbance_estimate = Vec3::Zero();
};

/// Everything the control law needs, precomputed once per episode.
struct ControllerTerms {
  /// force_unit: the model's force unit in the gains' units (UnitSystem::force_scale: F for an SI
  /// config, whose gains are SI; 1 otherwise). K_p and C carry a force (K_p nu and C e are
  /// forces), K_I and K_q its inverse (z2 = p - M K_I z3 + M T^T K_q C e is a momentum), so the
  /// model's are K_p / F, C / F, K_I F and K_q F.
  ControllerTerms(const VesselModel& vessel, const ControllerParams& params,
                  double force_unit = 1.0);

  Mat3 mass;
  Mat3 mass_inv;
  Mat3 damping;
  Vec3 kq;  ///< effective K_q: zero for the original controller
  Vec3 kp;
  Vec3 ki;
  Vec3 c;
  Vec3 b_hat;
};

/// Paper Eq. (10) as printed (K_z1 = K_q, T^-1 = T^T), the law used in episodes.
/// e = q - q* (error to the set-point, heading possibly wrapped), p body momenta, z3 integral state.
Vec3 ControlLawEq10(const ControllerTerms& k, const Rotation& rot, const Vec3& e, const Vec3& p,
                    const Vec3& z3);

/// The same law derived independently from the matching conditions (7)-(9): the momentum rate
/// that makes z2 follow the target dynamics (9), minus the plant's own terms. Tests compare it
/// with ControlLawEq10.
Vec3 ControlLawFromMatching(const ControllerTerms& k, const Rotation& rot, const Vec3& e,
                            const Vec3& p, const Vec3& z3);

/// z2 of the coordinate change (7): z2 = p - M K_I z3 + M T^-1 K_q grad Psi.
Vec3 Z2(const ControllerTerms& k, const Rotation& rot, const Vec3& e, const Vec3& p,
        const Vec3& z3);

/// The integral state's update law (11): z3_dot = -T^T grad_z1 Hd = -T^T C e.
Vec3 Z3Dot(const ControllerTerms& k, const Rotation& rot, const Vec3& e);

/// The desired Hamiltonian (8) with Psi = 1/2 e^T C e (13).
double DesiredEnergy(const ControllerTerms& k, const Vec3& e, const Vec3& z2, const Vec3& z3);

/// Target closed loop (9) in z coordinates: returns (z1_dot, z2_dot, z3_dot) stacked, given
/// z1 = e (psi = setpoint_psi + e.z()), z2 and z3.
Eigen::Matrix<double, 9, 1> TargetDynamics(const ControllerTerms& k, double psi, const Vec3& e,
                                           const Vec3& z2, const Vec3& z3);

}  // namespace dptune::sim
