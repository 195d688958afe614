#include "config/config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "common/check.hpp"
#include "common/field_error.hpp"
#include "common/hash.hpp"
#include "common/logging.hpp"
#include "config/config_proto.hpp"
#include "worker/sim/gains.hpp"
#include "worker/sim/sea_state.hpp"

namespace dptune {

extern const char kPaperConfigText[];  // generated from configs/paper.textproto

namespace {

using google::protobuf::RepeatedField;

// Collects the first parse error with its position.
class FirstErrorCollector : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!error.empty()) return;
    error = std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  std::string error;
};

// Reports "<source>: <field> = <value>: <rule>".
class Checker {
 public:
  explicit Checker(const std::string& source) : source_(source) {}

  Status Fail(const std::string& field, const std::string& value, const std::string& rule) const {
    return FieldError(source_ + ": " + field, value, rule);
  }
  Status Fail(const std::string& field, const std::string& rule) const {
    return InvalidArgument(source_ + ": " + field + ": " + rule);
  }

  // A vector of 3 (or empty: keep `out`), all finite.
  Status Vector3(const RepeatedField<double>& values, const std::string& field, sim::Vec3& out,
                 bool positive = false) const {
    if (values.empty()) return Status::Ok();
    if (values.size() != 3) {
      return Fail(field, std::to_string(values.size()) + " values", "expected 3 (x, y, psi)");
    }
    for (int i = 0; i < 3; ++i) {
      const std::string name = field + "[" + std::to_string(i) + "]";
      if (!std::isfinite(values[i])) return Fail(name, ExactNumber(values[i]), "must be finite");
      if (positive && !(values[i] > 0.0)) {
        return Fail(name, ExactNumber(values[i]),
                    "must be > 0 (the matrix must be positive definite)");
      }
      out[i] = values[i];
    }
    return Status::Ok();
  }

  Status Matrix3(const RepeatedField<double>& values, const std::string& field, sim::Mat3& out,
                 bool positive_definite) const {
    if (values.empty()) return Status::Ok();
    if (values.size() != 9) {
      return Fail(field, std::to_string(values.size()) + " values", "expected 9 (3x3, row-major)");
    }
    sim::Mat3 m;
    for (int i = 0; i < 9; ++i) {
      if (!std::isfinite(values[i])) {
        return Fail(field + "[" + std::to_string(i) + "]", ExactNumber(values[i]),
                    "must be finite");
      }
      m(i / 3, i % 3) = values[i];
    }
    const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
    if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
      return Fail(field, "must be symmetric");
    }
    const double smallest = Eigen::SelfAdjointEigenSolver<sim::Mat3>(m).eigenvalues().minCoeff();
    if (positive_definite && !(smallest > 0.0)) {
      return Fail(field,
                  "must be positive definite (smallest eigenvalue " + ExactNumber(smallest) + ")");
    }
    if (!positive_definite && smallest < -1e-12 * scale) {
      return Fail(field, "must be positive semi-definite (smallest eigenvalue " +
                             ExactNumber(smallest) + ")");
    }
    out = m;
    return Status::Ok();
  }

  Status Positive(double value, const std::string& field) const {
    if (!std::isfinite(value) || !(value > 0.0)) {
      return Fail(field, ExactNumber(value), "must be > 0");
    }
    return Status::Ok();
  }

 private:
  const std::string& source_;
};

#define DPTUNE_RETURN_IF_ERROR(expr)  \
  do {                                \
    Status status_ = (expr);          \
    if (!status_.ok()) return status_; \
  } while (false)

Status NonNegativeFinite(double value, const std::string& field, const Checker& check) {
  if (!std::isfinite(value) || value < 0.0) {
    return check.Fail(field, ExactNumber(value), "must be finite and >= 0");
  }
  return Status::Ok();
}

Status ConvertSeaState(const pb::SeaState& in, const std::string& field, const Checker& check,
                       sim::SeaStateParams& out) {
  if (in.code() < 0 || in.code() > sim::kMaxSeaStateCode) {
    return check.Fail(field + ".code", std::to_string(in.code()),
                      "must be in 0..9 (the sea-state codes of the paper's Table 4)");
  }
  out.code = in.code();
  if (in.has_hs_m()) {
    DPTUNE_RETURN_IF_ERROR(NonNegativeFinite(in.hs_m(), field + ".hs_m", check));
    out.hs_m = in.hs_m();
  }
  if (in.has_tp_s()) {
    DPTUNE_RETURN_IF_ERROR(check.Positive(in.tp_s(), field + ".tp_s"));
    out.tp_s = in.tp_s();
  }
  if (in.has_gamma()) {
    if (!std::isfinite(in.gamma()) || !(in.gamma() >= 1.0)) {
      return check.Fail(field + ".gamma", ExactNumber(in.gamma()),
                        "must be finite and >= 1 (1 = Pierson-Moskowitz)");
    }
    out.gamma = in.gamma();
  }
  // A direction in radians within one turn either way; a larger one is almost always degrees
  // typed by mistake (issue 16: `90` was accepted silently), so it is refused, naming the _deg
  // field that takes degrees. `name` is the direction without its unit ("wave_direction").
  const auto direction = [&](double v, const std::string& name) {
    const std::string rad = field + "." + name + "_rad";
    if (!std::isfinite(v)) return check.Fail(rad, ExactNumber(v), "must be finite");
    if (std::abs(v) > 2.0 * std::numbers::pi) {
      char radians[32];
      std::snprintf(radians, sizeof radians, "%.6g", v * std::numbers::pi / 180.0);
      return check.Fail(rad, ExactNumber(v),
                        "must be in [-2 pi, 2 pi] (radians; for " + ExactNumber(v) +
                            " degrees write " + name + "_deg: " + ExactNumber(v) + ", or " +
                            radians + " radians)");
    }
    return Status::Ok();
  };
  // The _deg twin of a direction, converted: only one of the two may be given (a _rad field of
  // proto3 without `optional` is "given" when it is not 0).
  const auto degrees = [&](bool has_deg, double deg, bool has_rad, const std::string& name,
                           double& out_rad) {
    if (!has_deg) return Status::Ok();
    const std::string f = field + "." + name + "_deg";
    if (has_rad) return check.Fail(f, "give " + name + "_rad or " + name + "_deg, not both");
    if (!std::isfinite(deg) || std::abs(deg) > 720.0) {
      return check.Fail(f, ExactNumber(deg), "must be in [-720, 720] (degrees)");
    }
    out_rad = deg * (std::numbers::pi / 180.0);
    return Status::Ok();
  };
  DPTUNE_RETURN_IF_ERROR(direction(in.wave_direction_rad(), "wave_direction"));
  DPTUNE_RETURN_IF_ERROR(direction(in.current_direction_rad(), "current_direction"));
  DPTUNE_RETURN_IF_ERROR(
      NonNegativeFinite(in.current_speed_mps(), field + ".current_speed_mps", check));
  out.wave_direction_rad = in.wave_direction_rad();
  out.current_direction_rad = in.current_direction_rad();
  DPTUNE_RETURN_IF_ERROR(degrees(in.has_wave_direction_deg(), in.wave_direction_deg(),
                                 in.wave_direction_rad() != 0.0, "wave_direction",
                                 out.wave_direction_rad));
  DPTUNE_RETURN_IF_ERROR(degrees(in.has_current_direction_deg(), in.current_direction_deg(),
                                 in.current_direction_rad() != 0.0, "current_direction",
                                 out.current_direction_rad));
  out.current_speed_mps = in.current_speed_mps();
  if (in.has_wind_speed_mps()) {
    DPTUNE_RETURN_IF_ERROR(NonNegativeFinite(in.wind_speed_mps(), field + ".wind_speed_mps", check));
    out.wind_speed_mps = in.wind_speed_mps();
  }
  if (in.has_wind_direction_rad()) {
    DPTUNE_RETURN_IF_ERROR(direction(in.wind_direction_rad(), "wind_direction"));
    out.wind_direction_rad = in.wind_direction_rad();
  }
  if (in.has_wind_direction_deg()) {
    double rad = 0.0;
    DPTUNE_RETURN_IF_ERROR(degrees(true, in.wind_direction_deg(), in.has_wind_direction_rad(),
                                   "wind_direction", rad));
    out.wind_direction_rad = rad;
  }
  if (in.has_components()) {
    if (in.components() < 0 || in.components() > 1024) {
      return check.Fail(field + ".components", std::to_string(in.components()),
                        "must be in 0..1024 (0 = mean loads only)");
    }
    out.components = in.components();
  }
  if (in.has_seed()) out.seed = in.seed();
  return Status::Ok();
}

// A vector of 3 limits (or empty: no limits), each finite and >= 0 (0 = unlimited).
Status Limits3(const RepeatedField<double>& values, const std::string& field, const Checker& check,
               sim::Vec3& out) {
  if (values.empty()) return Status::Ok();
  if (values.size() != 3) {
    return check.Fail(field, std::to_string(values.size()) + " values",
                      "expected 3 (surge, sway, yaw)");
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(values[i]) || values[i] < 0.0) {
      return check.Fail(field + "[" + std::to_string(i) + "]", ExactNumber(values[i]),
                        "must be finite and >= 0 (0 = unlimited)");
    }
    out[i] = values[i];
  }
  return Status::Ok();
}

Status ConvertThrusters(const pb::Thrusters& in, const Checker& check, sim::ThrusterParams& out) {
  DPTUNE_RETURN_IF_ERROR(Limits3(in.max_force(), "thrusters.max_force", check, out.max_force));
  DPTUNE_RETURN_IF_ERROR(Limits3(in.max_rate(), "thrusters.max_rate", check, out.max_rate));
  if (in.has_time_constant_s()) {
    DPTUNE_RETURN_IF_ERROR(check.Positive(in.time_constant_s(), "thrusters.time_constant_s"));
    out.time_constant_s = in.time_constant_s();
  }
  return Status::Ok();
}

// vessel.particulars into the loads' scaling (fields left out keep the supply vessel's).
Status ConvertParticulars(const pb::VesselParticulars& in, const Checker& check,
                          sim::EnvironmentScaling& out) {
  const std::string f = "vessel.particulars.";
  const auto positive = [&](bool has, double v, const char* name, double& to) {
    if (!has) return Status::Ok();
    DPTUNE_RETURN_IF_ERROR(check.Positive(v, f + name));
    to = v;
    return Status::Ok();
  };
  const auto coefficients = [&](const RepeatedField<double>& v, const char* name, sim::Vec3& to) {
    if (v.empty()) return Status::Ok();
    if (v.size() != 3) {
      return check.Fail(f + name, std::to_string(v.size()) + " values", "expected 3 (surge, sway, yaw)");
    }
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(v[i]) || v[i] < 0.0) {
        return check.Fail(f + name + "[" + std::to_string(i) + "]", ExactNumber(v[i]),
                          "must be finite and >= 0");
      }
      to[i] = v[i];
    }
    return Status::Ok();
  };
  double draught = 6.0;
  DPTUNE_RETURN_IF_ERROR(positive(in.has_mass_kg(), in.mass_kg(), "mass_kg", out.mass_kg));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_length_m(), in.length_m(), "length_m", out.length_m));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_beam_m(), in.beam_m(), "beam_m", out.drift_beam_m));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_draught_m(), in.draught_m(), "draught_m", draught));
  // The current's areas: given, or from the main dimensions when any of them is given (the
  // supply vessel's own 110 and 457 m^2 otherwise, which those dimensions round to).
  if (in.has_length_m() || in.has_beam_m() || in.has_draught_m()) {
    out.current_front_area_m2 = out.drift_beam_m * draught;
    out.current_side_area_m2 = out.length_m * draught;
  }
  DPTUNE_RETURN_IF_ERROR(positive(in.has_current_front_area_m2(), in.current_front_area_m2(),
                                  "current_front_area_m2", out.current_front_area_m2));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_current_side_area_m2(), in.current_side_area_m2(),
                                  "current_side_area_m2", out.current_side_area_m2));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_wind_front_area_m2(), in.wind_front_area_m2(),
                                  "wind_front_area_m2", out.wind_front_area_m2));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_wind_side_area_m2(), in.wind_side_area_m2(),
                                  "wind_side_area_m2", out.wind_side_area_m2));
  DPTUNE_RETURN_IF_ERROR(coefficients(in.current_coefficients(), "current_coefficients",
                                      out.current_coefficients));
  DPTUNE_RETURN_IF_ERROR(coefficients(in.wind_coefficients(), "wind_coefficients",
                                      out.wind_coefficients));
  DPTUNE_RETURN_IF_ERROR(coefficients(in.drift_coefficients(), "drift_coefficients",
                                      out.drift_coefficients));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_water_density_kg_m3(), in.water_density_kg_m3(),
                                  "water_density_kg_m3", out.water_density));
  DPTUNE_RETURN_IF_ERROR(positive(in.has_air_density_kg_m3(), in.air_density_kg_m3(),
                                  "air_density_kg_m3", out.air_density));
  return Status::Ok();
}

// force_unit: what the config's forces are divided by (UnitSystem; 1 in scaled units). The
// sea-state loads come in the model's units already (EnvironmentScaling).
Status ConvertDisturbance(const pb::Disturbance& in, double heading_rad,
                          const sim::EnvironmentScaling& scaling, double force_unit,
                          const Checker& check, sim::Disturbance& out) {
  double previous_start = -1.0;
  for (int i = 0; i < in.phase_size(); ++i) {
    const pb::DisturbancePhase& p = in.phase(i);
    const std::string field = "disturbance.phase[" + std::to_string(i) + "]";
    sim::DisturbancePhase phase;
    phase.start_time_s = p.start_time_s();
    if (!std::isfinite(p.start_time_s())) {
      return check.Fail(field + ".start_time_s", ExactNumber(p.start_time_s()), "must be finite");
    }
    if (i == 0 && p.start_time_s() != 0.0) {
      return check.Fail(field + ".start_time_s", ExactNumber(p.start_time_s()),
                        "the first phase must start at 0");
    }
    if (i > 0 && !(p.start_time_s() > previous_start)) {
      return check.Fail(
          field + ".start_time_s", ExactNumber(p.start_time_s()),
          "must be greater than the previous phase's start " + ExactNumber(previous_start));
    }
    previous_start = p.start_time_s();
    DPTUNE_RETURN_IF_ERROR(check.Vector3(p.constant(), field + ".constant", phase.constant));
    phase.constant /= force_unit;
    for (int j = 0; j < p.sinusoid_size(); ++j) {
      const pb::Sinusoid& s = p.sinusoid(j);
      const std::string sf = field + ".sinusoid[" + std::to_string(j) + "]";
      // proto3 enums are open: `axis: 77` parses (config_fuzz found it indexing past b(t)'s
      // three axes).
      if (s.axis() != pb::X && s.axis() != pb::Y && s.axis() != pb::PSI) {
        return check.Fail(sf + ".axis", std::to_string(static_cast<int>(s.axis())),
                          "must be X, Y or PSI");
      }
      if (!std::isfinite(s.amplitude())) {
        return check.Fail(sf + ".amplitude", ExactNumber(s.amplitude()), "must be finite");
      }
      if (!std::isfinite(s.frequency_hz()) || s.frequency_hz() < 0.0) {
        return check.Fail(sf + ".frequency_hz", ExactNumber(s.frequency_hz()),
                          "must be finite and >= 0");
      }
      if (!std::isfinite(s.phase_rad())) {
        return check.Fail(sf + ".phase_rad", ExactNumber(s.phase_rad()), "must be finite");
      }
      phase.sinusoids.push_back({static_cast<int>(s.axis()) - 1, s.amplitude() / force_unit,
                                 s.frequency_hz(), s.phase_rad()});
    }
    if (p.has_sea_state()) {
      sim::SeaStateParams sea;
      DPTUNE_RETURN_IF_ERROR(ConvertSeaState(p.sea_state(), field + ".sea_state", check, sea));
      const sim::DisturbancePhase loads = sim::ExpandSeaState(
          sea, heading_rad, phase.start_time_s, /*stream=*/static_cast<uint64_t>(i), scaling);
      phase.constant += loads.constant;
      phase.sinusoids.insert(phase.sinusoids.end(), loads.sinusoids.begin(),
                             loads.sinusoids.end());
    }
    out.phases.push_back(std::move(phase));
  }
  return Status::Ok();
}

// config.constraint into one sim::Constraint per axis it applies to. After the thrusters: the
// thruster kinds need the axis's force limit.
Status ConvertConstraints(const pb::RunConfig& config, const Checker& check,
                          sim::EpisodeSpec& spec) {
  for (int i = 0; i < config.constraint_size(); ++i) {
    const pb::Constraint& c = config.constraint(i);
    const std::string field = "constraint[" + std::to_string(i) + "]";
    sim::Constraint out;
    switch (c.kind()) {
      case pb::THRUSTER_USAGE: out.kind = sim::ConstraintKind::kThrusterUsage; break;
      case pb::SATURATED_TIME: out.kind = sim::ConstraintKind::kTimeSaturated; break;
      case pb::SETTLING_TIME: out.kind = sim::ConstraintKind::kSettlingTime; break;
      case pb::FOOTPRINT: out.kind = sim::ConstraintKind::kFootprint; break;
      default:
        return check.Fail(field + ".kind",
                          "must be given: THRUSTER_USAGE, SATURATED_TIME, SETTLING_TIME or FOOTPRINT");
    }
    if (!std::isfinite(c.max()) || !(c.max() > 0.0)) {
      return check.Fail(field + ".max", ExactNumber(c.max()), "must be finite and > 0");
    }
    out.max = c.max();
    // proto3 enums are open (see the sinusoid's axis): an undeclared number must not index.
    if (c.axis() != pb::AXIS_UNSPECIFIED && c.axis() != pb::X && c.axis() != pb::Y &&
        c.axis() != pb::PSI) {
      return check.Fail(field + ".axis", std::to_string(static_cast<int>(c.axis())),
                        "must be X, Y or PSI (or left out: every axis)");
    }
    const bool thrusters = out.kind == sim::ConstraintKind::kThrusterUsage ||
                           out.kind == sim::ConstraintKind::kTimeSaturated;
    if (out.kind == sim::ConstraintKind::kFootprint) {
      if (c.axis() != pb::AXIS_UNSPECIFIED) {
        return check.Fail(field + ".axis", "FOOTPRINT is of the position, not of an axis: leave it out");
      }
      spec.constraints.push_back(out);
      continue;
    }
    const int first = c.axis() == pb::AXIS_UNSPECIFIED ? 0 : static_cast<int>(c.axis()) - 1;
    const int last = c.axis() == pb::AXIS_UNSPECIFIED ? 2 : first;
    int added = 0;
    for (int axis = first; axis <= last; ++axis) {
      const bool limited = spec.thrusters.max_force[axis] > 0.0;
      if (thrusters && !limited) {
        if (c.axis() != pb::AXIS_UNSPECIFIED) {
          return check.Fail(field + ".axis", pb::Axis_Name(c.axis()),
                            "has no thrusters.max_force: its thruster usage has no limit to "
                            "measure against");
        }
        continue;
      }
      out.axis = axis;
      spec.constraints.push_back(out);
      ++added;
    }
    if (added == 0) {
      return check.Fail(field + ".kind", pb::ConstraintKind_Name(c.kind()),
                        "needs thrusters.max_force on some axis");
    }
  }
  return Status::Ok();
}

Status ConvertIntegrator(const pb::Integrator& in, double t_final, const Checker& check,
                         sim::IntegratorParams& out) {
  if (in.kind() == pb::RK4) out.kind = sim::IntegratorKind::kRk4;
  if (in.kind() == pb::DOP853) out.kind = sim::IntegratorKind::kDop853;
  if (in.step_control() == pb::PI_CONTROL) {
    if (!sim::IsAdaptive(out.kind)) {
      return check.Fail("integrator.step_control", "PI_CONTROL",
                        "only for the adaptive kinds DORMAND_PRINCE and DOP853 (RK4 takes "
                        "fixed steps of dt)");
    }
    out.step_control = sim::StepControl::kProportionalIntegral;
  }
  if (in.has_rtol()) {
    if (!std::isfinite(in.rtol()) || !(in.rtol() > 0.0) || !(in.rtol() < 1.0)) {
      return check.Fail("integrator.rtol", ExactNumber(in.rtol()), "must be > 0 and < 1");
    }
    out.rtol = in.rtol();
  }
  if (in.has_atol()) {
    DPTUNE_RETURN_IF_ERROR(check.Positive(in.atol(), "integrator.atol"));
    out.atol = in.atol();
  }
  if (in.has_dt()) {
    DPTUNE_RETURN_IF_ERROR(check.Positive(in.dt(), "integrator.dt"));
    if (in.dt() > t_final) {
      return check.Fail("integrator.dt", ExactNumber(in.dt()),
                        "must not exceed scenario.t_final_s = " + ExactNumber(t_final));
    }
    out.dt = in.dt();
  }
  if (in.has_max_steps()) {
    if (in.max_steps() < 1 || in.max_steps() > sim::kMaxIntegratorSteps) {
      return check.Fail("integrator.max_steps", std::to_string(in.max_steps()),
                        "must be in 1 .. " + std::to_string(sim::kMaxIntegratorSteps));
    }
    out.max_steps = in.max_steps();
  }
  // RK4 takes t_final / dt steps: more than max_steps can never finish (dt: 1e-300 ground on).
  if (out.kind == sim::IntegratorKind::kRk4 &&
      t_final / out.dt > static_cast<double>(out.max_steps)) {
    return check.Fail("integrator.dt", ExactNumber(out.dt),
                      "scenario.t_final_s / dt = " + ExactNumber(t_final / out.dt) +
                          " RK4 steps: more than integrator.max_steps = " +
                          std::to_string(out.max_steps));
  }
  if (in.has_max_step_size_s()) {
    DPTUNE_RETURN_IF_ERROR(check.Positive(in.max_step_size_s(), "integrator.max_step_size_s"));
    out.max_step_s = in.max_step_size_s();
  }
  if (in.has_divergence_bound()) {
    DPTUNE_RETURN_IF_ERROR(check.Positive(in.divergence_bound(), "integrator.divergence_bound"));
    out.divergence_bound = in.divergence_bound();
  }
  return Status::Ok();
}

// Valid UTF-8 (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF).
bool IsUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int extra = 0;
    unsigned min = 0;
    unsigned code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, min = 0x80, code = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, min = 0x800, code = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, min = 0x10000, code = c & 0x07;
    } else {
      return false;
    }
    if (i + static_cast<std::size_t>(extra) >= s.size()) return false;  // cut short
    for (int k = 1; k <= extra; ++k) {
      const auto b = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((b & 0xC0) != 0x80) return false;
      code = (code << 6) | (b & 0x3F);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
    i += static_cast<std::size_t>(extra) + 1;
  }
  return true;
}

// proto3 enums are open and strings are bytes to the text parser: `kind: 77` and a name with
// invalid UTF-8 both parse. One walk over every field set refuses both, naming the field
// ("cases[1].integrator.kind = 77: not a value of IntegratorKind (DORMAND_PRINCE, RK4, DOP853)").
Status CheckFieldValues(const google::protobuf::Message& message, const std::string& path,
                        const std::string& source) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Reflection* reflection = message.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  reflection->ListFields(message, &fields);
  for (const FieldDescriptor* field : fields) {
    const bool repeated = field->is_repeated();
    const int n = repeated ? reflection->FieldSize(message, field) : 1;
    for (int i = 0; i < n; ++i) {
      const std::string name = (path.empty() ? "" : path + ".") + field->name() +
                               (repeated ? "[" + std::to_string(i) + "]" : "");
      switch (field->cpp_type()) {
        case FieldDescriptor::CPPTYPE_ENUM: {
          const int value = repeated ? reflection->GetRepeatedEnumValue(message, field, i)
                                     : reflection->GetEnumValue(message, field);
          const google::protobuf::EnumDescriptor* type = field->enum_type();
          if (type->FindValueByNumber(value) == nullptr) {
            std::string allowed;
            for (int v = 0; v < type->value_count(); ++v) {
              if (type->value(v)->number() == 0) continue;  // *_UNSPECIFIED: leave it out
              allowed += (allowed.empty() ? "" : ", ") + type->value(v)->name();
            }
            return InvalidArgument(source + ": " + name + " = " + std::to_string(value) +
                                   ": not a value of " + type->name() + " (" + allowed + ")");
          }
          break;
        }
        case FieldDescriptor::CPPTYPE_STRING: {
          const std::string value = repeated ? reflection->GetRepeatedString(message, field, i)
                                             : reflection->GetString(message, field);
          if (!IsUtf8(value)) {
            return InvalidArgument(source + ": " + name + ": not valid UTF-8 text");
          }
          break;
        }
        case FieldDescriptor::CPPTYPE_MESSAGE: {
          const google::protobuf::Message& sub =
              repeated ? reflection->GetRepeatedMessage(message, field, i)
                       : reflection->GetMessage(message, field);
          DPTUNE_RETURN_IF_ERROR(CheckFieldValues(sub, name, source));
          break;
        }
        default:
          break;
      }
    }
  }
  return Status::Ok();
}

}  // namespace

Status CheckConfigValues(const pb::RunConfig& config, const std::string& source) {
  return CheckFieldValues(config, "", source);
}

Expected<pb::RunConfig> ParseConfigText(std::string_view text, const std::string& source) {
  pb::RunConfig config;
  google::protobuf::TextFormat::Parser parser;
  FirstErrorCollector errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(std::string(text), &config)) {
    return InvalidArgument(source + ":" + (errors.error.empty() ? "parse error" : errors.error));
  }
  DPTUNE_RETURN_IF_ERROR(CheckConfigValues(config, source));
  return config;
}

Expected<ConfigSummary> SummariseConfig(std::string_view text, const std::string& source) {
  auto config = ParseConfigText(text, source);
  if (!config.ok()) return config.status();
  ConfigSummary summary;
  if (auto episode = ToEpisodeSpec(*config, source); episode.ok()) {
    summary.episode = std::move(*episode);
  }
  for (const pb::Parameter& p : config->search()) {
    summary.search.push_back({p.name(), p.lower(), p.upper()});
  }
  summary.max_iterations = config->optimizer().max_iterations();
  return summary;
}

Expected<pb::RunConfig> LoadConfigFile(const std::string& path) {
  // A config is a small regular file: a directory, /dev/zero or a FIFO is refused before it is
  // read, and so is anything larger than kMaxConfigBytes.
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error && error != std::errc::no_such_file_or_directory) {
    return InvalidArgument(path + ": cannot open config file: " + error.message());
  }
  if (!std::filesystem::exists(status)) {
    return InvalidArgument(path + ": cannot open config file: no such file");
  }
  if (std::filesystem::is_directory(status)) {
    return InvalidArgument(path + ": is a directory: -c takes a config file (.textproto)");
  }
  if (!std::filesystem::is_regular_file(status)) {
    return InvalidArgument(path + ": not a regular file: -c takes a config file (.textproto)");
  }
  const auto size = std::filesystem::file_size(path, error);
  if (!error && size > kMaxConfigBytes) {
    return InvalidArgument(path + ": " + std::to_string(size) + " bytes: a config file may have " +
                           "at most " + std::to_string(kMaxConfigBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidArgument(path + ": cannot open config file");
  std::string text(kMaxConfigBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) return InvalidArgument(path + ": read error");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxConfigBytes) {  // it grew after the size check
    return InvalidArgument(path + ": a config file may have at most " +
                           std::to_string(kMaxConfigBytes) + " bytes");
  }
  return ParseConfigText(text, path);
}

std::string_view PaperConfigText() { return kPaperConfigText; }

pb::RunConfig PaperConfig() {
  auto config = ParseConfigText(PaperConfigText(), "configs/paper.textproto");
  DPTUNE_CHECK(config.ok());  // the embedded config is tested
  return *config;
}

Expected<sim::EpisodeSpec> ToEpisodeSpec(const pb::RunConfig& config, const std::string& source) {
  const Checker check(source);
  sim::EpisodeSpec spec;

  // SI (docs/sea-states.md, "Units"): the built-in vessel and gains are the paper's scaled ones,
  // so an SI config gives its own.
  const bool si = config.vessel().units() == pb::SI;
  if (si) {
    const std::string why = "vessel.units = SI needs it given (the built-in default is in the "
                            "paper's scaled units)";
    if (config.vessel().mass().empty()) return check.Fail("vessel.mass", why);
    if (config.vessel().damping().empty()) return check.Fail("vessel.damping", why);
    const pb::Gains& g = config.controller().gains();
    if (g.kq().empty()) return check.Fail("controller.gains.kq", why);
    if (g.kp().empty()) return check.Fail("controller.gains.kp", why);
    if (g.ki().empty()) return check.Fail("controller.gains.ki", why);
    if (g.c().empty()) return check.Fail("controller.gains.c", why);
  }

  DPTUNE_RETURN_IF_ERROR(check.Matrix3(config.vessel().mass(), "vessel.mass", spec.vessel.mass,
                                       /*positive_definite=*/true));
  DPTUNE_RETURN_IF_ERROR(check.Matrix3(config.vessel().damping(), "vessel.damping",
                                       spec.vessel.damping, /*positive_definite=*/false));

  const pb::Controller& c = config.controller();
  if (c.kind() == pb::ORIGINAL) spec.controller.kind = sim::ControllerKind::kOriginal;
  sim::ControllerGains& g = spec.controller.gains;
  DPTUNE_RETURN_IF_ERROR(check.Vector3(c.gains().kq(), "controller.gains.kq", g.kq));
  DPTUNE_RETURN_IF_ERROR(check.Vector3(c.gains().kp(), "controller.gains.kp", g.kp));
  DPTUNE_RETURN_IF_ERROR(check.Vector3(c.gains().ki(), "controller.gains.ki", g.ki));
  DPTUNE_RETURN_IF_ERROR(check.Vector3(c.gains().c(), "controller.gains.c", g.c));
  DPTUNE_RETURN_IF_ERROR(check.Vector3(c.disturbance_estimate(),
                                       "controller.disturbance_estimate",
                                       spec.controller.disturbance_estimate));
  DPTUNE_RETURN_IF_ERROR(ValidateGains(spec.controller, source));

  const pb::Scenario& s = config.scenario();
  DPTUNE_RETURN_IF_ERROR(check.Vector3(s.initial_q(), "scenario.initial_q", spec.scenario.initial_q));
  DPTUNE_RETURN_IF_ERROR(check.Vector3(s.initial_p(), "scenario.initial_p", spec.scenario.initial_p));
  DPTUNE_RETURN_IF_ERROR(
      check.Vector3(s.initial_z3(), "scenario.initial_z3", spec.scenario.initial_z3));
  DPTUNE_RETURN_IF_ERROR(check.Vector3(s.setpoint(), "scenario.setpoint", spec.scenario.setpoint));
  if (s.has_t_final_s()) {
    DPTUNE_RETURN_IF_ERROR(check.Positive(s.t_final_s(), "scenario.t_final_s"));
    spec.scenario.t_final_s = s.t_final_s();
  }

  // An SI config's forces into the model's units: divided by one force unit F (moments by F x 1 m),
  // exactly (a power of two). The gains stay SI: ControllerTerms converts them.
  double force_unit = 1.0;
  if (si) {
    // From a model boat to the largest ship, with room: outside, F (and the conversions) would
    // leave the range of doubles or mean a mass typed in the wrong unit.
    if (!(spec.vessel.mass(0, 0) >= 1e-3 && spec.vessel.mass(0, 0) <= 1e13)) {
      return check.Fail("vessel.mass[0]", ExactNumber(spec.vessel.mass(0, 0)),
                        "must be in [1e-3, 1e13] kg for vessel.units = SI (the surge inertia)");
    }
    force_unit = sim::SiForceUnit(spec.vessel.mass(0, 0));
    spec.units.force_unit_n = force_unit;
    spec.vessel.mass /= force_unit;
    spec.vessel.damping /= force_unit;
    spec.controller.disturbance_estimate /= force_unit;
    spec.scenario.initial_p /= force_unit;
    spec.scenario.initial_z3 /= force_unit;
  }

  sim::EnvironmentScaling scaling;
  DPTUNE_RETURN_IF_ERROR(ConvertParticulars(config.vessel().particulars(), check, scaling));
  if (si) scaling.si_force_unit_n = force_unit;
  DPTUNE_RETURN_IF_ERROR(ConvertDisturbance(config.disturbance(), spec.scenario.setpoint.z(),
                                            scaling, force_unit, check, spec.disturbance));
  DPTUNE_RETURN_IF_ERROR(
      ConvertIntegrator(config.integrator(), spec.scenario.t_final_s, check, spec.integrator));
  spec.cost.wrap_heading = config.cost().wrap_heading();
  if (const auto& w = config.cost().weights(); !w.empty()) {
    if (w.size() != 3) {
      return check.Fail("cost.weights", std::to_string(w.size()) + " values",
                        "must be 3 (x, y, psi), or none for [1, 1, 1]");
    }
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(w[i]) || w[i] < 0.0) {
        return check.Fail("cost.weights[" + std::to_string(i) + "]", ExactNumber(w[i]),
                          "must be finite and >= 0");
      }
    }
    if (w[0] == 0.0 && w[1] == 0.0 && w[2] == 0.0) {
      return check.Fail("cost.weights", "[0, 0, 0]", "must not all be 0 (nothing would be scored)");
    }
    spec.cost.weights = sim::Vec3(w[0], w[1], w[2]);
  }
  DPTUNE_RETURN_IF_ERROR(ConvertThrusters(config.thrusters(), check, spec.thrusters));
  spec.thrusters.max_force /= force_unit;
  spec.thrusters.max_rate /= force_unit;
  DPTUNE_RETURN_IF_ERROR(ConvertConstraints(config, check, spec));
  // Sinusoidal disturbances (sea states) as tables, once per spec: every episode of the spec,
  // on every thread and worker, then looks b(t) up instead of summing its sines
  // (worker/sim/disturbance.hpp; docs/sea-states.md, "Cost").
  spec.disturbance.Sample(spec.scenario.t_final_s);
  return spec;
}

namespace {

// Replaces the repeated field `to` by `from` when `from` is given (MergeFrom would append).
void ReplaceIfSet(const RepeatedField<double>& from, RepeatedField<double>* to) {
  if (!from.empty()) *to = from;
}

pb::RunConfig WithCase(const pb::RunConfig& config, const pb::ScenarioCase& c) {
  pb::RunConfig merged = config;
  merged.clear_cases();
  pb::Scenario* s = merged.mutable_scenario();
  const pb::Scenario& o = c.scenario();
  if (!o.name().empty()) s->set_name(o.name());
  ReplaceIfSet(o.initial_q(), s->mutable_initial_q());
  ReplaceIfSet(o.initial_p(), s->mutable_initial_p());
  ReplaceIfSet(o.initial_z3(), s->mutable_initial_z3());
  ReplaceIfSet(o.setpoint(), s->mutable_setpoint());
  if (o.has_t_final_s()) s->set_t_final_s(o.t_final_s());
  if (c.disturbance().phase_size() > 0) *merged.mutable_disturbance() = c.disturbance();
  return merged;
}

}  // namespace

std::string ParticularsWarning(const pb::RunConfig& config, const std::string& source) {
  if (config.vessel().has_particulars()) return "";
  if (config.vessel().mass().empty() && config.vessel().damping().empty()) return "";
  const auto has_sea_state = [](const pb::Disturbance& d) {
    return std::any_of(d.phase().begin(), d.phase().end(),
                       [](const pb::DisturbancePhase& p) { return p.has_sea_state(); });
  };
  bool sea = has_sea_state(config.disturbance());
  for (const pb::ScenarioCase& c : config.cases()) sea = sea || has_sea_state(c.disturbance());
  if (!sea) return "";
  const pb::RunConfig paper = PaperConfig();
  const auto same = [](const RepeatedField<double>& a, const RepeatedField<double>& b) {
    return a.empty() || std::equal(a.begin(), a.end(), b.begin(), b.end());
  };
  if (same(config.vessel().mass(), paper.vessel().mass()) &&
      same(config.vessel().damping(), paper.vessel().damping())) {
    return "";
  }
  const sim::EnvironmentScaling d;
  char defaults[256];
  std::snprintf(defaults, sizeof defaults,
                "mass_kg %g, length_m %g, beam_m %g, draught_m 6, current areas %g/%g m^2, wind "
                "areas %g/%g m^2",
                d.mass_kg, d.length_m, d.drift_beam_m, d.current_front_area_m2,
                d.current_side_area_m2, d.wind_front_area_m2, d.wind_side_area_m2);
  return source + ": vessel.mass/damping are not the paper's supply vessel, but its sea-state "
                  "loads use that vessel's particulars (" + defaults +
         "; docs/sea-states.md): give your vessel's in vessel.particulars";
}

Expected<std::vector<ScenarioSpec>> ToScenarios(const pb::RunConfig& config,
                                                const std::string& source) {
  if (const std::string warning = ParticularsWarning(config, source); !warning.empty()) {
    spdlog::warn("{}", warning);
  }
  std::vector<ScenarioSpec> scenarios;
  if (config.cases_size() == 0) {
    auto spec = ToEpisodeSpec(config, source);
    if (!spec.ok()) return spec.status();
    const std::string& name = config.scenario().name();
    scenarios.push_back({name.empty() ? "scenario" : name, std::move(*spec), 1.0});
    return scenarios;
  }
  const Checker check(source);
  std::set<std::string> names;
  double weight_sum = 0.0;
  for (int i = 0; i < config.cases_size(); ++i) {
    const pb::ScenarioCase& c = config.cases(i);
    std::string name = c.name().empty() ? "case" + std::to_string(i) : c.name();
    const std::string field = "cases[" + std::to_string(i) + "]";
    if (!names.insert(name).second) {
      return check.Fail(field + ".name", "\"" + name + "\"", "two cases have this name");
    }
    if (name.find_first_of(",\n\"") != std::string::npos) {
      return check.Fail(field + ".name", "\"" + name + "\"",
                        "must not contain commas, quotes or newlines (it names a CSV column)");
    }
    double weight = 1.0;
    if (c.has_weight()) {
      if (!std::isfinite(c.weight()) || c.weight() < 0.0) {
        return check.Fail(field + ".weight", ExactNumber(c.weight()), "must be finite and >= 0");
      }
      weight = c.weight();
    }
    weight_sum += weight;
    auto spec = ToEpisodeSpec(WithCase(config, c), source + ": " + field + " (" + name + ")");
    if (!spec.ok()) return spec.status();
    scenarios.push_back({std::move(name), std::move(*spec), weight});
  }
  if (config.cost().aggregation() == pb::WEIGHTED_SUM && !(weight_sum > 0.0)) {
    return check.Fail("cases[*].weight", "all 0", "WEIGHTED_SUM needs a positive weight");
  }
  return scenarios;
}

Status ValidateGains(const sim::ControllerParams& controller, const std::string& source) {
  const Checker check(source);
  const sim::ControllerGains& g = controller.gains;
  const bool needs_kq = controller.kind == sim::ControllerKind::kModified;
  for (int i = 0; i < 3; ++i) {
    const std::string index = "[" + std::to_string(i) + "]";
    const std::string rule = "must be > 0 (the matrix must be positive definite)";
    if (needs_kq && !(g.kq[i] > 0.0 && std::isfinite(g.kq[i]))) {
      return check.Fail("controller.gains.kq" + index, ExactNumber(g.kq[i]), rule);
    }
    if (!(g.kp[i] > 0.0 && std::isfinite(g.kp[i]))) {
      return check.Fail("controller.gains.kp" + index, ExactNumber(g.kp[i]), rule);
    }
    if (!(g.ki[i] > 0.0 && std::isfinite(g.ki[i]))) {
      return check.Fail("controller.gains.ki" + index, ExactNumber(g.ki[i]), rule);
    }
    if (!(g.c[i] > 0.0 && std::isfinite(g.c[i]))) {
      return check.Fail("controller.gains.c" + index, ExactNumber(g.c[i]), rule);
    }
  }
  return Status::Ok();
}

Expected<std::vector<SearchParameter>> ToSearchSpace(const pb::RunConfig& config,
                                                     const std::string& source) {
  const Checker check(source);
  std::vector<SearchParameter> space;
  std::set<std::string> seen;
  const bool original = config.controller().kind() == pb::ORIGINAL;
  for (int i = 0; i < config.search_size(); ++i) {
    const pb::Parameter& p = config.search(i);
    const std::string field = "search[" + std::to_string(i) + "]";
    if (!sim::IsGainName(p.name())) {
      return check.Fail(field + ".name", "\"" + p.name() + "\"",
                        "unknown gain (expected kq1..kq3, kp1..kp3, ki1..ki3 or c1..c3)");
    }
    if (!seen.insert(p.name()).second) {
      return check.Fail(field + ".name", "\"" + p.name() + "\"", "listed twice");
    }
    const std::string named = field + " (" + p.name() + ")";
    if (!std::isfinite(p.lower())) {
      return check.Fail(named + ".lower", ExactNumber(p.lower()), "must be finite");
    }
    if (!std::isfinite(p.upper())) {
      return check.Fail(named + ".upper", ExactNumber(p.upper()), "must be finite");
    }
    if (!(p.lower() < p.upper())) {
      return check.Fail(named + ".lower", ExactNumber(p.lower()),
                        "must be < upper = " + ExactNumber(p.upper()));
    }
    if (original && !sim::GainAffects(sim::ControllerKind::kOriginal, p.name())) {
      return check.Fail(named, "the original controller has no K_q: tuning it changes nothing");
    }
    if (!(p.lower() > 0.0)) {
      return check.Fail(named + ".lower", ExactNumber(p.lower()),
                        "must be > 0 (the controller needs positive-definite gains)");
    }
    space.push_back({p.name(), p.lower(), p.upper()});
  }
  return space;
}

Status ApplyGainAssignments(std::string_view text, sim::ControllerGains& gains,
                            std::vector<std::string>* names) {
  std::string item;
  std::istringstream in{std::string(text)};
  std::set<std::string> seen;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      return InvalidArgument("--gains: \"" + item + "\": expected name=value");
    }
    const std::string name = item.substr(0, eq);
    double* slot = sim::GainSlot(gains, name);
    if (slot == nullptr) {
      return InvalidArgument("--gains: \"" + name +
                             "\": unknown gain (expected kq1..kq3, kp1..kp3, ki1..ki3 or c1..c3)");
    }
    if (!seen.insert(name).second) {
      return InvalidArgument("--gains: " + name + " is given twice");
    }
    // Decimal only (from_chars takes no hex and no locale): "0x10" is refused, not read as 16.
    const std::string value = item.substr(eq + 1);
    const char* begin = value.data() + (value.starts_with('+') ? 1 : 0);
    const char* end = value.data() + value.size();
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(begin, end, v, std::chars_format::general);
    if (begin == end || ec != std::errc() || ptr != end || !std::isfinite(v)) {
      return InvalidArgument("--gains: " + name + " = \"" + value +
                             "\": not a finite decimal number");
    }
    *slot = v;
    if (names != nullptr) names->push_back(name);
  }
  return Status::Ok();
}

uint64_t ConfigHash(const pb::RunConfig& config) {
  return Fnv1a64(config.SerializeAsString());
}

}  // namespace dptune
