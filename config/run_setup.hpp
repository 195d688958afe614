#pragma once
/// A tuning run's validated set-up, built once from the config at the edge: the config layer's
/// entry points (LoadRunSetup, ParseRunSetup, DecodeRunSetup; LoadScoring for `simulate`, whose
/// config needs no search block; SummariseConfig, config.hpp, for the report). Past them no
/// protobuf type is seen: the run, the worker, the report and `simulate` take plain structs.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/config.hpp"
#include "config/objective.hpp"
#include "coordinator/pso/islands.hpp"
#include "coordinator/pso/options.hpp"
#include "coordinator/pso/pareto.hpp"
#include "worker/sim/episode.hpp"

namespace dptune {

struct RunSetup {
  /// The config as loaded, with the seed override applied: in protobuf text format (what a
  /// results directory's config.textproto holds) and serialised (what RunSpec carries to workers;
  /// config_hash is its hash).
  std::string config_text;
  std::string config_bytes;
  std::string source;  ///< file name (or "configs/paper.textproto") for messages
  uint64_t config_hash = 0;
  sim::EpisodeSpec episode;  ///< the baseline: the config's own gains (= scenarios[0].episode)
  /// Every candidate is simulated in each scenario (one, unless the config lists `cases`).
  std::vector<ScenarioSpec> scenarios;
  std::vector<Objective> objectives{Objective::kIse};  ///< >= 1; two or more: multi-objective
  Aggregation aggregation = Aggregation::kMean;
  pso::MopsoOptions mopso;  ///< used when objectives.size() >= 2
  std::vector<SearchParameter> search;
  std::vector<std::string> names;  ///< search[i].name
  pso::Bounds bounds;
  pso::SwarmOptions swarm;
  pso::IslandOptions islands;  ///< optimizer.islands / migration_interval (K = 1: one swarm)
  bool cache = true;
  /// optimizer.prune (default on): episodes get their particle's personal best as a cost bound.
  /// Never in a multi-objective run.
  bool prune = true;
  /// The integral an episode's cost bound applies to: the first objective's.
  sim::CostIntegral bound_on() const { return IntegralOf(objectives.front()); }

  bool multi_objective() const { return objectives.size() >= 2; }
  /// config `constraint` entries (the same in every scenario's episode): candidates are ranked
  /// by Deb's rules (SwarmCost, coordinator/scoring.hpp).
  bool constrained() const { return !episode.constraints.empty(); }
  /// The scenarios' episodes, in order (what an evaluator runs jobs of).
  std::vector<sim::EpisodeSpec> ScenarioEpisodes() const {
    std::vector<sim::EpisodeSpec> out;
    for (const ScenarioSpec& s : scenarios) out.push_back(s.episode);
    return out;
  }
};

/// How a run scores a gain set, without the rest of the run (what `simulate` needs of a config,
/// which may lack a search block): its scenarios, objectives and aggregation.
struct Scoring {
  std::vector<ScenarioSpec> scenarios;
  std::vector<Objective> objectives{Objective::kIse};
  Aggregation aggregation = Aggregation::kMean;
  std::string config_text;  ///< the config in text format (what `simulate -o` records)
};

/// A stop criterion that a resume changed (`--resume DIR -c CONFIG` with a config that differs
/// from the run's own in its stop criteria only; issue 13, item 16).
struct StopCriterionChange {
  int iteration = 0;   ///< the iteration the resumed run continued from
  std::string field;   ///< e.g. "optimizer.max_iterations"
  std::string from;    ///< the value in effect before ("none" for an unset target_cost)
  std::string to;      ///< the value in effect after
};

/// How `after` (a resume's config) differs from `before` (the run's own) when only the stop
/// criteria differ: optimizer.max_iterations, max_stall_iterations, max_wall_time_s and
/// target_cost, each as its effective value (iteration left 0). Anything else that differs is
/// refused, naming the first such field, and so is a new max_iterations of a multi-objective run
/// (its mutation decays over max_iterations: a longer run would not have been the same run).
Expected<std::vector<StopCriterionChange>> StopCriteriaChanges(const RunSetup& before,
                                                               const RunSetup& after);

/// What an optimizer message that leaves `bounds` / `topology` unset gets: chosen by measurement
/// over the shipped problems (docs/optimizer.md, bench/optimizer_bench).
inline constexpr pso::BoundHandling kDefaultBoundHandling = pso::BoundHandling::kClamp;
inline constexpr pso::Topology kDefaultTopology = pso::Topology::kGlobal;

/// The swarm as a log line names it: "30", or "8 islands x 40".
inline std::string SwarmLabel(const RunSetup& setup) {
  const int size = setup.multi_objective() ? setup.mopso.swarm_size : setup.swarm.swarm_size;
  if (setup.islands.islands <= 1) return std::to_string(size);
  return std::to_string(setup.islands.islands) + " islands x " + std::to_string(size);
}

/// A gain of a result that lies on its search bound (issue 13, item 7): the box, not the physics,
/// chose it.
struct GainAtBound {
  std::string name;
  const char* side = "";  ///< "lower" or "upper"
};

/// The gains of `position` within 1e-9 of the box's width of a bound (CLAMP puts them exactly
/// there; REFLECT and RANDOM_BACK near it), in search order.
std::vector<GainAtBound> GainsAtBounds(const RunSetup& setup, const std::vector<double>& position);

/// The warning for a result with gains on bounds: which, and what to do about it. "" for none.
std::string AtBoundsAdvice(const std::vector<GainAtBound>& at_bounds);

/// Loads `path` (or the paper's config when empty) and makes the set-up.
Expected<RunSetup> LoadRunSetup(const std::string& path, std::optional<uint64_t> seed_override);

/// The set-up of a config in protobuf text format (a results directory's config.textproto;
/// `source` names it in messages).
Expected<RunSetup> ParseRunSetup(std::string_view text, const std::string& source,
                                 std::optional<uint64_t> seed_override = std::nullopt);

/// The set-up of a serialised config (RunSpec.config: a worker's copy of its coordinator's run).
Expected<RunSetup> DecodeRunSetup(std::string_view bytes, const std::string& source);

/// Loads `path` (or the paper's config when empty) for `simulate`: its scoring, validated as
/// MakeRunSetup validates it; the config needs no search block. `source` receives the name
/// messages use for it.
Expected<Scoring> LoadScoring(const std::string& path, std::string* source = nullptr);
/// The scoring of a config in protobuf text format.
Expected<Scoring> ParseScoring(std::string_view text, const std::string& source);

}  // namespace dptune
