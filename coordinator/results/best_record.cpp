#include "coordinator/results/best_record.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "common/files.hpp"
#include "common/json_number.hpp"

namespace dptune::results {
namespace {

using nlohmann::json;

// Reads the fields of one best.json object, keeping the first problem found ("<source>:
// <prefix><field>: <what>") so that each field is one line of the parser.
class FieldReader {
 public:
  FieldReader(const json& object, const std::string& source, std::string prefix = "")
      : object_(object), source_(source), prefix_(std::move(prefix)) {}

  const json* Find(const char* field, bool required) {
    auto it = object_.find(field);
    if (it == object_.end()) {
      if (required) Problem(field, "missing");
      return nullptr;
    }
    return &*it;
  }

  void String(const char* field, std::string& out, bool required = false) {
    if (const json* v = Find(field, required)) {
      if (v->is_string()) {
        out = v->get<std::string>();
      } else {
        Problem(field, "not a string");
      }
    }
  }

  template <typename Int>
  void Integer(const char* field, Int& out, bool required = false) {
    if (const json* v = Find(field, required)) {
      // Parsed text keeps a non-negative integer as unsigned; a json built in memory as signed.
      const bool non_negative =
          v->is_number_unsigned() || (v->is_number_integer() && v->get<int64_t>() >= 0);
      if (non_negative &&
          v->get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<Int>::max())) {
        out = static_cast<Int>(v->get<uint64_t>());
      } else {
        Problem(field, "not a non-negative integer");
      }
    }
  }

  /// A number, or null for +inf (the file's form of a missing or infeasible cost).
  void NumberOrInfinity(const char* field, double& out, bool required = false) {
    if (const json* v = Find(field, required)) {
      if (v->is_number()) {
        out = v->get<double>();
      } else if (v->is_null()) {
        out = std::numeric_limits<double>::infinity();
      } else {
        Problem(field, "not a number or null");
      }
    }
  }

  void Number(const char* field, double& out) {
    if (const json* v = Find(field, false)) {
      if (v->is_number()) {
        out = v->get<double>();
      } else {
        Problem(field, "not a number");
      }
    }
  }

  void Strings(const char* field, std::vector<std::string>& out) {
    if (const json* v = Find(field, false)) {
      if (!v->is_array()) return Problem(field, "not an array");
      for (const json& e : *v) {
        if (!e.is_string()) return Problem(field, "holds a non-string");
        out.push_back(e.get<std::string>());
      }
    }
  }

  void Problem(const std::string& field, const std::string& what) {
    if (status_.ok()) status_ = InvalidArgument(source_ + ": " + prefix_ + field + ": " + what);
  }

  /// Takes over the first problem of a reader of a nested object.
  void Adopt(const FieldReader& nested) {
    if (status_.ok()) status_ = nested.status_;
  }

  const Status& status() const { return status_; }

 private:
  const json& object_;
  const std::string& source_;
  std::string prefix_;
  Status status_ = Status::Ok();
};

}  // namespace

std::optional<double> BestRecord::Gain(const std::string& name) const {
  for (const auto& [n, v] : gains) {
    if (n == name) return v;
  }
  return std::nullopt;
}

json ToJson(const BestRecord& r) {
  json j;
  j["run_id"] = r.run_id;
  j["cost"] = NumberOrNull(r.cost);
  j["gains"] = json::object();
  for (const auto& [name, value] : r.gains) j["gains"][name] = value;
  j["iterations"] = r.iterations;
  j["evaluations"] = r.evaluations;
  j["cache_hits"] = r.cache_hits;  // episodes answered by the cache
  j["episodes"] = r.episodes;      // one per (candidate, scenario), cache hits included
  j["simulated"] = r.simulated;
  j["rhs_evaluations"] = r.rhs_evaluations;  // of the episodes simulated
  j["episodes_pruned"] = r.episodes_pruned;  // simulated episodes stopped at their cost bound
  j["scenarios"] = r.scenarios;
  j["aggregation"] = r.aggregation;
  j["objectives"] = r.objectives;
  j["stop_reason"] = r.stop_reason;
  j["at_bounds"] = json::object();
  for (const auto& [name, side] : r.at_bounds) j["at_bounds"][name] = side;
  if (!r.cases.empty()) {
    j["cases"] = json::array();
    for (const BestCase& c : r.cases) {
      j["cases"].push_back({{"name", c.name}, {"cost", NumberOrNull(c.cost)}});
    }
  }
  j["stop_criteria_changes"] = json::array();
  for (const BestStopCriterionChange& c : r.stop_criteria_changes) {
    j["stop_criteria_changes"].push_back(
        {{"iteration", c.iteration}, {"field", c.field}, {"from", c.from}, {"to", c.to}});
  }
  if (!r.stop_detail.empty()) j["stop_detail"] = r.stop_detail;
  if (r.constraints) j["constraints"] = *r.constraints;
  j["seed"] = r.seed;
  j["elapsed_s"] = r.elapsed_s;
  j["evaluator"] = r.evaluator;
  j["config_hash"] = r.config_hash;
  j["controller"] = r.controller;
  j["state"] = r.state;
  if (r.pareto_size) j["pareto_size"] = *r.pareto_size;
  if (r.pick_weights) j["pick_weights"] = *r.pick_weights;
  return j;
}

Expected<BestRecord> ParseBestRecord(const json& j, const std::string& source) {
  if (!j.is_object()) return InvalidArgument(source + ": not a JSON object");
  BestRecord r;
  FieldReader f(j, source);
  f.String("run_id", r.run_id, true);
  f.NumberOrInfinity("cost", r.cost, true);
  if (const json* gains = f.Find("gains", true)) {
    if (!gains->is_object()) {
      f.Problem("gains", "not an object");
    } else {
      for (const auto& [name, value] : gains->items()) {
        if (!value.is_number()) {
          f.Problem("gains." + name, "not a number (the run has no best yet?)");
          break;
        }
        r.gains.emplace_back(name, value.get<double>());
      }
    }
  }
  f.Integer("iterations", r.iterations, true);
  f.Integer("evaluations", r.evaluations, true);
  f.Integer("cache_hits", r.cache_hits);
  f.Integer("episodes", r.episodes);
  f.Integer("simulated", r.simulated);
  f.Integer("rhs_evaluations", r.rhs_evaluations);
  f.Integer("episodes_pruned", r.episodes_pruned);
  f.Strings("scenarios", r.scenarios);
  f.String("aggregation", r.aggregation);
  f.Strings("objectives", r.objectives);
  f.String("stop_reason", r.stop_reason);
  if (const json* bounds = f.Find("at_bounds", false)) {
    if (!bounds->is_object()) {
      f.Problem("at_bounds", "not an object");
    } else {
      for (const auto& [name, side] : bounds->items()) {
        if (!side.is_string() || (side != "lower" && side != "upper")) {
          f.Problem("at_bounds." + name, "not \"lower\" or \"upper\"");
          break;
        }
        r.at_bounds.emplace_back(name, side.get<std::string>());
      }
    }
  }
  if (const json* cases = f.Find("cases", false)) {
    if (!cases->is_array()) {
      f.Problem("cases", "not an array");
    } else {
      for (size_t i = 0; i < cases->size() && f.status().ok(); ++i) {
        const json& c = (*cases)[i];
        const std::string at = "cases[" + std::to_string(i) + "]";
        if (!c.is_object()) {
          f.Problem(at, "not an object");
          break;
        }
        FieldReader cf(c, source, at + ".");
        BestCase bc;
        cf.String("name", bc.name, true);
        cf.NumberOrInfinity("cost", bc.cost, true);
        f.Adopt(cf);
        r.cases.push_back(bc);
      }
    }
  }
  if (const json* changes = f.Find("stop_criteria_changes", false)) {
    if (!changes->is_array()) {
      f.Problem("stop_criteria_changes", "not an array");
    } else {
      for (size_t i = 0; i < changes->size() && f.status().ok(); ++i) {
        const json& c = (*changes)[i];
        const std::string at = "stop_criteria_changes[" + std::to_string(i) + "]";
        if (!c.is_object()) {
          f.Problem(at, "not an object");
          break;
        }
        FieldReader cf(c, source, at + ".");
        BestStopCriterionChange change;
        cf.Integer("iteration", change.iteration, true);
        cf.String("field", change.field, true);
        cf.String("from", change.from, true);
        cf.String("to", change.to, true);
        f.Adopt(cf);
        r.stop_criteria_changes.push_back(change);
      }
    }
  }
  f.String("stop_detail", r.stop_detail);
  if (const json* constraints = f.Find("constraints", false)) r.constraints = *constraints;
  f.Integer("seed", r.seed);
  f.Number("elapsed_s", r.elapsed_s);
  f.String("evaluator", r.evaluator);
  f.String("config_hash", r.config_hash);
  f.String("controller", r.controller);
  f.String("state", r.state);
  if (f.Find("pareto_size", false) != nullptr) {
    int64_t size = 0;
    f.Integer("pareto_size", size);
    r.pareto_size = size;
  }
  if (const json* weights = f.Find("pick_weights", false)) {
    std::vector<double> w;
    if (!weights->is_array()) {
      f.Problem("pick_weights", "not an array");
    } else {
      for (const json& e : *weights) {
        if (!e.is_number()) {
          f.Problem("pick_weights", "holds a non-number");
          break;
        }
        w.push_back(e.get<double>());
      }
    }
    r.pick_weights = std::move(w);
  }
  if (!f.status().ok()) return f.status();
  return r;
}

Expected<BestRecord> ReadBestRecord(const std::string& path) {
  auto text = ReadFile(path);
  if (!text.ok()) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    return InvalidArgument(path + ": cannot read (is " + (dir.empty() ? "." : dir) +
                           " a results directory?)");
  }
  const json j = json::parse(*text, nullptr, false);
  if (j.is_discarded()) return InvalidArgument(path + ": not JSON");
  return ParseBestRecord(j, path);
}

Status WriteBestRecord(const std::string& path, const BestRecord& record) {
  return WriteFileAtomically(path, ToJson(record).dump(2) + "\n");
}

}  // namespace dptune::results
