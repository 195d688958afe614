#pragma once
/// A tuning run's validated set-up, built once from the config at the edge.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "coordinator/objectives.hpp"
#include "coordinator/pso/islands.hpp"
#include "coordinator/pso/options.hpp"
#include "coordinator/pso/pareto.hpp"
#include "worker/sim/episode.hpp"

namespace dptune {

struct RunSetup {
  pb::RunConfig config;  ///< as loaded, with the seed override applied
  std::string source;    ///< file name (or "configs/paper.textproto") for messages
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
};

/// The config's scoring, validated as MakeRunSetup validates it.
Expected<Scoring> ToScoring(const pb::RunConfig& config, const std::string& source);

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

/// Converts the optimizer message into swarm options (unset fields keep the paper's defaults,
/// bounds and topology the measured ones above). Refuses a topology the MATLAB variant cannot
/// have. Precondition: CheckConfigValues passed (MakeRunSetup checks it first).
Expected<pso::SwarmOptions> ToSwarmOptions(const pb::Optimizer& optimizer);

/// The multi-objective PSO's options from the same message (archive_size, mutation_rate, and the
/// shared swarm_size, inertia, c1, c2, max_iterations, seed).
pso::MopsoOptions ToMopsoOptions(const pb::Optimizer& optimizer);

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

/// Validates everything a run needs: episode, search space (at least one parameter), optimiser.
Expected<RunSetup> MakeRunSetup(pb::RunConfig config, const std::string& source,
                                std::optional<uint64_t> seed_override);

/// Loads `path` (or the paper's config when empty) and makes the set-up.
Expected<RunSetup> LoadRunSetup(const std::string& path, std::optional<uint64_t> seed_override);

}  // namespace dptune
