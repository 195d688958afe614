#pragma once
// best.json, the record of a run's best (README, "Use": the results files): one struct, written by
// the run loop (single- and multi-objective) and read back, validated, by `dptune best --dir` and
// `dptune simulate --best`. (The report still shows every key of the file as it finds it.)

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/status.hpp"

namespace dptune::results {

struct BestCase {
  std::string name;
  double cost = 0.0;  ///< +inf for a failed case (null in the file)
};

struct BestStopCriterionChange {
  int iteration = 0;
  std::string field;
  std::string from;
  std::string to;
};

/// The fields of best.json. Those marked "optional" are absent from files of runs that do not
/// have them (and from older files); readers see them as empty/unset.
struct BestRecord {
  std::string run_id;
  /// The best cost: ISE or the configured objective, the front's pick for a multi-objective run;
  /// +inf when there is no (feasible) best yet (null in the file).
  double cost = 0.0;
  /// The best gains by name. Written in search order; read back in the file's key order
  /// (nlohmann-json writes an object's keys sorted): look gains up by name.
  std::vector<std::pair<std::string, double>> gains;
  int iterations = 0;
  int64_t evaluations = 0;
  int64_t cache_hits = 0;
  int64_t episodes = 0;
  int64_t simulated = 0;
  int64_t rhs_evaluations = 0;
  int64_t episodes_pruned = 0;
  std::vector<std::string> scenarios;
  std::string aggregation;
  std::vector<std::string> objectives;
  std::string stop_reason;  ///< "running" until the run has finished
  /// Gains of the best on a bound of the search box: (name, "lower" / "upper").
  std::vector<std::pair<std::string, std::string>> at_bounds;
  std::vector<BestCase> cases;  ///< optional: the best's cost per case, once finished
  std::vector<BestStopCriterionChange> stop_criteria_changes;
  std::string stop_detail;                ///< optional, e.g. "interrupted"
  std::optional<nlohmann::json> constraints;  ///< optional: constrained runs
  uint64_t seed = 0;
  double elapsed_s = 0.0;
  std::string evaluator;
  std::string config_hash;
  std::string controller;
  std::string state;  ///< "finished", "running" or "interrupted"
  std::optional<int64_t> pareto_size;          ///< optional: multi-objective runs
  std::optional<std::vector<double>> pick_weights;  ///< optional: multi-objective runs

  /// The value of gain `name`, if the record has it.
  std::optional<double> Gain(const std::string& name) const;
};

/// The record as best.json holds it (non-finite costs as null).
nlohmann::json ToJson(const BestRecord& record);

/// Reads a parsed best.json. Needs run_id, cost (a number or null), gains (an object of numbers),
/// iterations and evaluations; every other field is optional but, when present, must have its
/// type. InvalidArgument naming `source` and the field otherwise.
Expected<BestRecord> ParseBestRecord(const nlohmann::json& json, const std::string& source);

/// Reads and parses the file at `path` (InvalidArgument naming it when it cannot be read, is not
/// JSON or not a best record).
Expected<BestRecord> ReadBestRecord(const std::string& path);

/// Writes the record to `path` atomically (2-space indented JSON and a newline).
Status WriteBestRecord(const std::string& path, const BestRecord& record);

}  // namespace dptune::results
