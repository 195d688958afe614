#include "coordinator/gain_sets.hpp"

#include <cmath>

#include "worker/episode_summary.hpp"
#include "worker/sim/gains.hpp"

namespace dptune {
namespace {

std::string SearchNames(const RunSetup& setup) {
  std::string names;
  for (const std::string& n : setup.names) names += (names.empty() ? "" : ", ") + n;
  return names;
}

// A JSON value as an error message shows it: a scalar as written (a string cut to 40 characters),
// an array or object by its kind only (a line may nest them thousands deep).
std::string Shown(const nlohmann::json& v) {
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    return nlohmann::json(s.size() > 40 ? s.substr(0, 40) + "..." : s).dump();
  }
  return v.dump();
}

Expected<double> GainValue(const nlohmann::json& v, const std::string& what) {
  if (!v.is_number()) {
    return InvalidArgument(what + ": " + Shown(v) + " is not a number");
  }
  const double value = v.get<double>();
  if (!std::isfinite(value)) return InvalidArgument(what + ": must be finite");
  return value;
}

}  // namespace

Expected<std::vector<double>> GainSetFromJson(const RunSetup& setup, const nlohmann::json& j) {
  const size_t n = setup.names.size();
  std::vector<double> values(n);
  if (j.is_array()) {
    if (j.size() != n) {
      return InvalidArgument("an array of " + std::to_string(j.size()) + " values: the search "
                             "space has " + std::to_string(n) + " gains (" + SearchNames(setup) +
                             ", in that order)");
    }
    for (size_t i = 0; i < n; ++i) {
      auto value = GainValue(j[i], "[" + std::to_string(i) + "] (" + setup.names[i] + ")");
      if (!value.ok()) return value.status();
      values[i] = *value;
    }
    return values;
  }
  if (!j.is_object()) {
    return InvalidArgument("a gain set is a JSON object ({\"" + setup.names.front() +
                           "\": ...}) or an array of the values of " + SearchNames(setup));
  }
  std::vector<bool> given(n, false);
  for (const auto& [name, v] : j.items()) {
    size_t i = 0;
    while (i < n && setup.names[i] != name) ++i;
    if (i == n) {
      return InvalidArgument(name + ": not a gain of the search space (" + SearchNames(setup) +
                             "); the config fixes the others");
    }
    auto value = GainValue(v, name);
    if (!value.ok()) return value.status();
    values[i] = *value;
    given[i] = true;
  }
  std::string missing;
  for (size_t i = 0; i < n; ++i) {
    if (!given[i]) missing += (missing.empty() ? "" : ", ") + setup.names[i];
  }
  if (!missing.empty()) return InvalidArgument("missing " + missing + " (every free gain is needed)");
  return values;
}

Status CheckCostBound(const RunSetup& setup, double bound) {
  if (std::isnan(bound)) return InvalidArgument("bound: must be a number (inf: none)");
  if (setup.multi_objective() && !std::isinf(bound)) {
    return InvalidArgument("bound: a multi-objective config has no single cost to bound");
  }
  return Status::Ok();
}

Expected<GainSetRequest> GainSetRequestFromJson(const RunSetup& setup, const nlohmann::json& j) {
  GainSetRequest request;
  if (!j.is_object() || !j.contains("gains")) {
    auto values = GainSetFromJson(setup, j);
    if (!values.ok()) return values.status();
    request.values = std::move(*values);
    return request;
  }
  for (const auto& [key, value] : j.items()) {
    if (key == "gains") {
      auto values = GainSetFromJson(setup, value);
      if (!values.ok()) return values.status();
      request.values = std::move(*values);
    } else if (key == "bound") {
      if (!value.is_number()) return InvalidArgument("bound: " + Shown(value) + " is not a number");
      request.bound = value.get<double>();
      if (Status s = CheckCostBound(setup, request.bound); !s.ok()) return s;
    } else if (key == "id") {
      // A scalar: an id is copied into the answer, and a nested value would be copied (and
      // printed) recursively.
      if (!value.is_string() && !value.is_number()) {
        return InvalidArgument("id: " + Shown(value) + ": must be a string or a number");
      }
      if (value.is_string() && value.get_ref<const std::string&>().size() > 256) {
        return InvalidArgument("id: a string of more than 256 characters");
      }
      request.id = value;
    } else {
      return InvalidArgument(key + ": not a key of a gain set line (gains, bound, id)");
    }
  }
  return request;
}

Status CheckGainSet(const RunSetup& setup, std::span<const double> values) {
  // Every gain is a diagonal entry of a positive definite matrix (ValidateGains' rule; K_q only
  // where the controller has it), said in the names the input used.
  for (size_t i = 0; i < values.size() && i < setup.names.size(); ++i) {
    if (!sim::GainAffects(setup.episode.controller.kind, setup.names[i])) continue;
    if (!(values[i] > 0.0) || !std::isfinite(values[i])) {
      return InvalidArgument(setup.names[i] + " = " + ExactNumber(values[i]) +
                             ": must be > 0 (the matrix must be positive definite)");
    }
  }
  return Status::Ok();
}

nlohmann::json ScoreToJson(const RunSetup& setup, const ScoredCandidate& scored) {
  nlohmann::json j;
  j["cost"] = NumberOrNull(scored.objectives.front());
  j["status"] = sim::ToString(scored.status);
  if (setup.multi_objective()) {
    nlohmann::json objectives = nlohmann::json::object();
    for (size_t k = 0; k < setup.objectives.size(); ++k) {
      objectives[std::string(ToString(setup.objectives[k]))] = NumberOrNull(scored.objectives[k]);
    }
    j["objectives"] = objectives;
  }
  if (setup.scenarios.size() > 1) {
    nlohmann::json cases = nlohmann::json::object();
    for (size_t s = 0; s < setup.scenarios.size(); ++s) {
      cases[setup.scenarios[s].name] = NumberOrNull(scored.per_scenario[s]);
    }
    j["cases"] = cases;
  }
  if (setup.constrained()) {
    // Deb's rules (docs/optimizer.md, "Constraints"): known only for an episode run to its end.
    const bool measured = scored.status == sim::EpisodeStatus::kOk;
    j["violation"] = measured ? nlohmann::json(scored.violation) : nlohmann::json();
    j["feasible"] = measured ? nlohmann::json(scored.violation == 0.0) : nlohmann::json();
  }
  return j;
}

}  // namespace dptune
