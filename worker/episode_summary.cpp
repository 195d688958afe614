#include "worker/episode_summary.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/check.hpp"
#include "common/files.hpp"
#include "worker/candidate.hpp"
#include "worker/sim/gains.hpp"

namespace dptune {
namespace {

std::string Fixed(double v, int digits) {
  if (std::isnan(v)) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

}  // namespace

EpisodeSummary SimulateWithMetrics(const sim::EpisodeSpec& spec) {
  EpisodeSummary summary;
  summary.spec = spec;
  sim::EpisodeOptions options;
  options.record_trajectory = true;
  summary.result = sim::RunEpisode(spec, options);
  sim::Trajectory& recorded = summary.result.trajectory;
  recorded.disturbance.reserve(recorded.t.size());
  for (double t : recorded.t) {
    recorded.disturbance.push_back(spec.disturbance.empty() ? sim::Vec3::Zero()
                                                             : spec.disturbance.At(t));
  }
  // Outputs are in the config's units: an SI config's forces and momenta back in N and N s.
  if (spec.units.si()) {
    const double f = spec.units.force_unit_n;
    for (auto* column : {&recorded.p, &recorded.tau, &recorded.z3, &recorded.tau_commanded,
                         &recorded.disturbance}) {
      for (sim::Vec3& v : *column) v *= f;
    }
  }
  const sim::Trajectory& tr = recorded;
  if (tr.t.size() >= 2) {
    const double setpoint[3] = {spec.scenario.setpoint[0], spec.scenario.setpoint[1],
                                spec.scenario.setpoint[2]};
    sim::StepResponse response = sim::ComputeStepResponse(tr.t, sim::Positions(tr), setpoint);
    summary.axes = response.axes;
    summary.step = response.step;
    if (summary.result.status == sim::EpisodeStatus::kOk) summary.footprint = response.footprint;
  }
  summary.constraints = MeasureCandidateConstraints(spec);
  return summary;
}

nlohmann::json ConstraintsToJson(const std::vector<sim::Constraint>& constraints,
                                 const std::vector<sim::ConstraintValue>& values) {
  constexpr const char* kAxes[3] = {"x", "y", "psi"};
  nlohmann::json out = nlohmann::json::array();
  for (size_t k = 0; k < values.size() && k < constraints.size(); ++k) {
    const sim::Constraint& c = constraints[k];
    nlohmann::json m = {{"kind", sim::ToString(c.kind)},
                        {"max", c.max},
                        {"value", NumberOrNull(values[k].value)},
                        {"violation", values[k].violation},
                        {"binds", values[k].value >= 0.99 * c.max}};
    if (c.kind != sim::ConstraintKind::kFootprint) m["axis"] = kAxes[c.axis];
    out.push_back(std::move(m));
  }
  return out;
}

nlohmann::json SummaryToJson(const EpisodeSummary& summary) {
  const sim::EpisodeResult& r = summary.result;
  nlohmann::json j;
  j["status"] = sim::ToString(r.status);
  j["ise"] = NumberOrNull(r.ise);
  j["iae"] = NumberOrNull(r.iae);
  j["itae"] = NumberOrNull(r.itae);
  j["effort"] = NumberOrNull(r.effort);
  j["cost"] = NumberOrNull(r.cost());
  j["steps"] = r.steps;
  j["rejected_steps"] = r.rejected_steps;
  j["rhs_evaluations"] = r.rhs_evaluations;
  j["t_end_s"] = r.t_end;
  nlohmann::json axes;
  for (int axis = 0; axis < 3; ++axis) {
    const sim::StepInfo& s = summary.axes[axis];
    axes["q" + std::to_string(axis + 1)] = {
        {"rise_time_s", NumberOrNull(s.rise_time_s)},
        {"settling_time_s", NumberOrNull(s.settling_time_s)},
        {"overshoot_pct", NumberOrNull(s.overshoot_pct)},
        {"undershoot_pct", NumberOrNull(s.undershoot_pct)},
        {"initial_value", NumberOrNull(s.initial_value)},
        {"final_value", NumberOrNull(s.final_value)},
        {"step", summary.step[axis]},
    };
  }
  j["axes"] = axes;
  if (summary.footprint) {
    const sim::Footprint& f = *summary.footprint;
    j["footprint"] = {{"from_s", f.from_s},
                      {"mean_position_error_m", f.mean_position_error},
                      {"max_position_error_m", f.max_position_error},
                      {"radius95_m", f.radius95},
                      {"mean_heading_error_rad", f.mean_heading_error},
                      {"max_heading_error_rad", f.max_heading_error},
                      {"samples", f.samples}};
  } else {
    j["footprint"] = nullptr;
  }
  const sim::EpisodeSpec& spec = summary.spec;
  // Thruster limits (null = unlimited) and the time spent at them, per axis (surge, sway, yaw).
  const auto limits = [](const sim::Vec3& v) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) a.push_back(v[i] > 0.0 ? nlohmann::json(v[i]) : nlohmann::json());
    return a;
  };
  const sim::ThrusterParams& th = spec.thrusters;
  const double f = spec.units.force_scale();
  j["thrusters"] = {
      {"limited", th.any()},
      {"max_force", limits(th.max_force * f)},
      {"max_rate", limits(th.max_rate * f)},
      {"time_constant_s", th.HasDynamics() ? nlohmann::json(th.time_constant_s > 0.0
                                                                 ? th.time_constant_s
                                                                 : sim::kDefaultActuatorTimeConstantS)
                                           : nlohmann::json()},
      {"saturated_time_s",
       {r.saturated_time_s.x(), r.saturated_time_s.y(), r.saturated_time_s.z()}},
      {"rate_limited_time_s",
       {r.rate_limited_time_s.x(), r.rate_limited_time_s.y(), r.rate_limited_time_s.z()}},
  };
  // What the episode was asked to do, for plots of it: the set-point and the times at which the
  // disturbance's phases start (step changes of b(t)).
  j["setpoint"] = {spec.scenario.setpoint[0], spec.scenario.setpoint[1], spec.scenario.setpoint[2]};
  j["phase_starts_s"] = nlohmann::json::array();
  for (const sim::DisturbancePhase& phase : spec.disturbance.phases) {
    j["phase_starts_s"].push_back(phase.start_time_s);
  }
  j["units"] = UnitsJson(spec.units);
  if (!spec.constraints.empty()) {
    // Measured only for an episode that ran to its end: otherwise null (neither feasible nor not).
    const bool measured = summary.constraints.size() == spec.constraints.size();
    j["constraints"] = {
        {"feasible", measured ? nlohmann::json(sim::TotalViolation(summary.constraints) == 0.0)
                              : nlohmann::json()},
        {"violation", measured ? nlohmann::json(sim::TotalViolation(summary.constraints))
                               : nlohmann::json()},
        {"measures", ConstraintsToJson(spec.constraints, summary.constraints)}};
  }
  j["controller"] = sim::ToString(spec.controller.kind);
  j["controller_note"] = sim::ControllerTitle(spec.controller.kind, true);
  nlohmann::json gains;
  for (std::string_view name : sim::kGainNames) {
    gains[std::string(name)] = *sim::GetGain(spec.controller.gains, name);
  }
  j["gains"] = gains;
  j["integrator"] = {{"kind", sim::ToString(spec.integrator.kind)},
                     {"rtol", spec.integrator.rtol},
                     {"atol", spec.integrator.atol},
                     {"step_control", sim::ToString(spec.integrator.step_control)},
                     {"dt", spec.integrator.dt}};
  return j;
}

std::string SummaryToText(const EpisodeSummary& summary) {
  const sim::EpisodeResult& r = summary.result;
  std::ostringstream out;
  out << "controller  " << sim::ControllerTitle(summary.spec.controller.kind, true) << "\n";
  const sim::ControllerGains& g = summary.spec.controller.gains;
  out << "gains       K_q = diag(" << g.kq.x() << ", " << g.kq.y() << ", " << g.kq.z()
      << ")  K_p = diag(" << g.kp.x() << ", " << g.kp.y() << ", " << g.kp.z() << ")  K_I = diag("
      << g.ki.x() << ", " << g.ki.y() << ", " << g.ki.z() << ")  C = diag(" << g.c.x() << ", "
      << g.c.y() << ", " << g.c.z() << ")\n";
  out << "status      " << sim::ToString(r.status) << " (t = " << Fixed(r.t_end, 2) << " s, "
      << r.steps << " steps, " << r.rejected_steps << " rejected, " << r.rhs_evaluations
      << " rhs evaluations)\n";
  char line[256];
  std::snprintf(line, sizeof line, "cost        ISE %.6g   IAE %.6g   ITAE %.6g   effort %.6g\n",
                r.ise, r.iae, r.itae, r.effort);
  out << line;
  out << "units       "
      << (summary.spec.units.si()
              ? "SI: forces N, moments N m, effort N^2 s (and (N m)^2 s), gains SI\n"
              : "the paper's scaled model: forces m g, moments m g L (docs/sea-states.md)\n");
  if (summary.spec.thrusters.any()) {
    const sim::Vec3& sat = r.saturated_time_s;
    const sim::Vec3& rl = r.rate_limited_time_s;
    std::snprintf(line, sizeof line,
                  "thrusters   saturated %.1f / %.1f / %.1f s   rate limited %.1f / %.1f / %.1f s\n",
                  sat.x(), sat.y(), sat.z(), rl.x(), rl.y(), rl.z());
    out << line;
  }
  out << "axis   rise [s]  settling [s]  overshoot [%]  undershoot [%]  final\n";
  const char* names[3] = {"q1 x ", "q2 y ", "q3 psi"};
  // The heading as a person reads it, in degrees (the JSON keeps radians).
  constexpr double kDegrees = 180.0 / std::numbers::pi;
  const char* units[3] = {" m", " m", " deg"};
  for (int axis = 0; axis < 3; ++axis) {
    const sim::StepInfo& s = summary.axes[axis];
    std::snprintf(line, sizeof line, "%-6s %9s %13s %14s %15s  %.3g%s%s\n", names[axis],
                  Fixed(s.rise_time_s, 2).c_str(), Fixed(s.settling_time_s, 2).c_str(),
                  Fixed(s.overshoot_pct, 2).c_str(), Fixed(s.undershoot_pct, 2).c_str(),
                  s.final_value * (axis == 2 ? kDegrees : 1.0), units[axis],
                  summary.step[axis] ? "" : "  (no step: starts at the set-point)");
    out << line;
  }
  if (summary.footprint) {
    const sim::Footprint& f = *summary.footprint;
    std::snprintf(line, sizeof line,
                  "footprint   from t = %.1f s: position error mean %.3g, max %.3g, 95 %% radius "
                  "%.3g m; heading error mean %.3g, max %.3g deg\n",
                  f.from_s, f.mean_position_error, f.max_position_error, f.radius95,
                  f.mean_heading_error * kDegrees, f.max_heading_error * kDegrees);
    out << line;
  } else {
    out << "footprint   n/a (an axis never settles)\n";
  }
  return out.str();
}

sim::Trajectory EverySample(const sim::Trajectory& in, size_t every) {
  sim::Trajectory out;
  for (size_t i = 0; i < in.t.size(); i += std::max<size_t>(every, 1)) {
    out.t.push_back(in.t[i]);
    out.q.push_back(in.q[i]);
    out.p.push_back(in.p[i]);
    out.tau.push_back(in.tau[i]);
    out.z3.push_back(in.z3[i]);
    if (i < in.tau_commanded.size()) out.tau_commanded.push_back(in.tau_commanded[i]);
    if (i < in.disturbance.size()) out.disturbance.push_back(in.disturbance[i]);
  }
  return out;
}

nlohmann::json UnitsJson(const sim::UnitSystem& units) {
  if (units.si()) {
    return {{"system", "SI"},         {"length", "m"},      {"angle", "rad"},
            {"time", "s"},            {"force", "N"},       {"moment", "N*m"},
            {"effort", "N^2*s"},      {"ise", "m^2*s"},     {"iae", "m*s"},
            {"itae", "m*s^2"},        {"gains", "SI"},      {"force_unit_n", units.force_unit_n}};
  }
  return {{"system", "scaled"}, {"length", "m"},      {"angle", "rad"},      {"time", "s"},
          {"force", "m*g"},     {"moment", "m*g*L"},  {"effort", "(m*g)^2*s"},
          {"ise", "m^2*s"},     {"iae", "m*s"},       {"itae", "m*s^2"},     {"gains", "scaled"}};
}

nlohmann::json TrajectoryUnitsJson(const sim::UnitSystem& units) {
  // The force and moment units: N and N m for SI, else the scaled model's m g and m g L.
  const std::string force = units.si() ? "N" : "m*g";
  const std::string moment = units.si() ? "N*m" : "m*g*L";
  nlohmann::json u = nlohmann::json::object();
  u["t"] = "s";
  u["q1"] = u["q2"] = "m";
  u["q3"] = "rad";
  // p = M nu: the force unit times seconds.
  u["p1"] = u["p2"] = force + "*s";
  u["p3"] = moment + "*s";
  for (const char* prefix : {"tau", "tau_cmd", "b"}) {
    const std::string p(prefix);
    u[p + "1"] = u[p + "2"] = force;
    u[p + "3"] = moment;
  }
  // z3 = -int T^T C e dt (Eq. 7 with Psi = e^T C e / 2, Eq. 13): C e is a force, so for SI the
  // force unit times seconds; the scaled model's C has no unit of its own, so its z3 is named by
  // the error's unit times seconds times C.
  u["z3_1"] = u["z3_2"] = units.si() ? force + "*s" : "C*m*s";
  u["z3_3"] = units.si() ? moment + "*s" : "C*rad*s";
  return u;
}

namespace {

// The text printf's "%.<digits>g" (fixed: "%.<digits>f") gives, by std::to_chars, which is
// specified to print as printf does in the C locale and is several times faster than it: a
// sea-state run writes six trajectories of 150,001 rows.
void AppendNumber(std::string& out, double v, int digits, bool fixed = false) {
  // The longest: "%.2f" of -DBL_MAX, 309 digits, a sign, the point and 2 decimals.
  char buffer[400];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v,
                                       fixed ? std::chars_format::fixed
                                             : std::chars_format::general,
                                       digits);
  DPTUNE_CHECK(ec == std::errc());
  out.append(buffer, end);
}

void AppendColumns(std::string& out, const sim::Vec3& v) {
  for (int k = 0; k < 3; ++k) {
    out += ',';
    AppendNumber(out, v[k], 9);
  }
}

}  // namespace

Status WriteTrajectoryCsv(const std::string& path, const sim::Trajectory& tr) {
  // The commanded force only exists (and gets its columns) when thruster limits are configured.
  const bool commanded = !tr.tau_commanded.empty() && tr.tau_commanded.size() == tr.t.size();
  const bool disturbance = tr.disturbance.size() == tr.t.size() && !tr.t.empty();
  std::string text = "t,q1,q2,q3,p1,p2,p3,tau1,tau2,tau3,z3_1,z3_2,z3_3";
  if (commanded) text += ",tau_cmd1,tau_cmd2,tau_cmd3";
  text += disturbance ? ",b1,b2,b3\n" : "\n";
  text.reserve(tr.t.size() * (commanded ? 250 : 200));
  // Each row as "%.2f,%.9g,...,%.9g\n" would print it.
  for (size_t i = 0; i < tr.t.size(); ++i) {
    AppendNumber(text, tr.t[i], 2, /*fixed=*/true);
    AppendColumns(text, tr.q[i]);
    AppendColumns(text, tr.p[i]);
    AppendColumns(text, tr.tau[i]);
    AppendColumns(text, tr.z3[i]);
    if (commanded) AppendColumns(text, tr.tau_commanded[i]);
    if (disturbance) AppendColumns(text, tr.disturbance[i]);
    text += '\n';
  }
  return WriteFileAtomically(path, text);
}

}  // namespace dptune
