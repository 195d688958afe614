#include "worker/sim/controller.hpp"

#include <Eigen/LU>

#include "worker/sim/closed_loop_lanes.hpp"

namespace dptune::sim {

const char* ToString(ControllerKind kind) {
  switch (kind) {
    case ControllerKind::kModified:
      return "modified";
    case ControllerKind::kOriginal:
      return "original";
  }
  return "?";
}

std::optional<ControllerKind> ControllerKindNamed(std::string_view name) {
  for (ControllerKind kind : {ControllerKind::kModified, ControllerKind::kOriginal}) {
    if (name == ToString(kind)) return kind;
  }
  return std::nullopt;
}

std::string ControllerDescription(ControllerKind kind, bool with_source) {
  if (kind == ControllerKind::kOriginal) {
    return with_source ? "reconstruction of ref. [27], see docs/controllers.md" : "reconstruction";
  }
  return with_source ? "dynamic IDA-PBC, paper Eq. 10" : "dynamic IDA-PBC";
}

std::string ControllerTitle(ControllerKind kind, bool with_source) {
  return std::string(ToString(kind)) + " (" + ControllerDescription(kind, with_source) + ")";
}

ControllerTerms::ControllerTerms(const VesselModel& vessel, const ControllerParams& params,
                                 double force_unit)
    : mass(vessel.mass),
      mass_inv(vessel.mass.inverse()),
      damping(vessel.damping),
      kq(params.kind == ControllerKind::kModified ? Vec3(params.gains.kq * force_unit)
                                                  : Vec3::Zero()),
      kp(params.gains.kp / force_unit),
      ki(params.gains.ki * force_unit),
      c(params.gains.c / force_unit),
      b_hat(params.disturbance_estimate) {}

Vec3 ControlLawEq10(const ControllerTerms& k, const Rotation& rot, const Vec3& e, const Vec3& p,
                    const Vec3& z3) {
  // The episodes' own arithmetic (closed_loop_lanes.hpp), so that a trajectory's tau is the bits
  // the right-hand side saw.
  lanes::LoopCoefficients<double> coefficients;
  coefficients.SetLane(0, k, Vec3::Zero(), Vec3::Ones(), false);
  double nu[3];
  lanes::MulMat(coefficients.mass_inv, p.data(), nu);
  Vec3 tau;
  lanes::ControlLaw(coefficients, rot.c, rot.s, e.data(), nu, z3.data(), tau.data());
  return tau;
}

Vec3 Z2(const ControllerTerms& k, const Rotation& rot, const Vec3& e, const Vec3& p,
        const Vec3& z3) {
  const Vec3 grad = k.c.cwiseProduct(e);
  return p - k.mass * k.ki.cwiseProduct(z3) +
         k.mass * rot.T().transpose() * k.kq.cwiseProduct(grad);
}

Vec3 Z3Dot(const ControllerTerms& k, const Rotation& rot, const Vec3& e) {
  return -rot.ApplyTranspose(k.c.cwiseProduct(e));
}

Vec3 ControlLawFromMatching(const ControllerTerms& k, const Rotation& rot, const Vec3& e,
                            const Vec3& p, const Vec3& z3) {
  // Written with full matrices on purpose: it must not share the grouping of ControlLawEq10.
  const Mat3 t = rot.T();
  const Mat3 kq = k.kq.asDiagonal();
  const Mat3 kp = k.kp.asDiagonal();
  const Mat3 ki = k.ki.asDiagonal();
  const Mat3 cm = k.c.asDiagonal();
  const Vec3 grad = cm * e;
  const Vec3 z2 = p - k.mass * ki * z3 + k.mass * t.transpose() * kq * grad;
  // Target dynamics (9): z2_dot = -T^T grad_z1 Hd - K_p grad_z2 Hd, z3_dot = -T^T grad_z1 Hd.
  const Vec3 z2_dot = -t.transpose() * grad - kp * k.mass_inv * z2;
  const Vec3 z3_dot = -t.transpose() * grad;
  // Time derivative of (7): z2_dot = p_dot - M K_I z3_dot + M d/dt[T^T K_q grad Psi], with
  // d/dt T^T = (dT/dpsi psi_dot)^T, psi_dot = r, and d/dt grad Psi = C q_dot = C T M^-1 p.
  const Vec3 nu = k.mass_inv * p;
  const Mat3 t_dot = rot.dTdpsi() * nu.z();
  const Vec3 q_dot = t * nu;
  const Vec3 transform_dot = t_dot.transpose() * kq * grad + t.transpose() * kq * cm * q_dot;
  const Vec3 p_dot_required = z2_dot + k.mass * ki * z3_dot - k.mass * transform_dot;
  // Plant (4): p_dot = -D M^-1 p + tau + T^T b, with the controller's estimate of b.
  return p_dot_required + k.damping * nu - t.transpose() * k.b_hat;
}

double DesiredEnergy(const ControllerTerms& k, const Vec3& e, const Vec3& z2, const Vec3& z3) {
  return 0.5 * e.dot(k.c.cwiseProduct(e)) + 0.5 * z2.dot(k.mass_inv * z2) +
         0.5 * z3.dot(k.ki.cwiseProduct(z3));
}

Eigen::Matrix<double, 9, 1> TargetDynamics(const ControllerTerms& k, double psi, const Vec3& e,
                                           const Vec3& z2, const Vec3& z3) {
  const Mat3 t = Rotation(psi).T();
  const Vec3 grad1 = k.c.cwiseProduct(e);   // grad_z1 Hd
  const Vec3 grad2 = k.mass_inv * z2;       // grad_z2 Hd
  const Vec3 grad3 = k.ki.cwiseProduct(z3);  // grad_z3 Hd
  Eigen::Matrix<double, 9, 1> out;
  out.segment<3>(0) = -k.kq.cwiseProduct(grad1) + t * grad2 + t * grad3;
  out.segment<3>(3) = -t.transpose() * grad1 - k.kp.cwiseProduct(grad2);
  out.segment<3>(6) = -t.transpose() * grad1;
  return out;
}

}  // namespace dptune::sim
