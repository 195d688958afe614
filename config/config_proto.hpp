#pragma once
/// The config layer's inside: parsing protobuf text format (idl/config.proto) and converting the
/// message into the plain structs of config.hpp and run_setup.hpp, validating every field on the
/// way. Only the config layer, its tests and the fuzzers include this; the rest of the house
/// (the run, the worker, the report, `simulate`, the Python module) starts from LoadRunSetup & co.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.hpp"
#include "config.pb.h"
#include "config/config.hpp"
#include "config/run_setup.hpp"
#include "worker/sim/episode.hpp"

namespace dptune {

/// Parses protobuf text format. Errors name the source, line and column. Enum numbers the schema
/// does not declare and strings that are not UTF-8 are refused, naming the field.
Expected<pb::RunConfig> ParseConfigText(std::string_view text, const std::string& source);
/// Every enum field holds a number its enum declares, and every string is UTF-8 (proto3 enums are
/// open and the text parser takes any bytes): one walk over the whole message, naming the first
/// bad field. ParseConfigText and MakeRunSetup (for configs built in code) call it.
Status CheckConfigValues(const pb::RunConfig& config, const std::string& source);
/// Reads and parses a config file: a regular file of at most kMaxConfigBytes.
Expected<pb::RunConfig> LoadConfigFile(const std::string& path);
/// The paper's Section 5 configuration (configs/paper.textproto, embedded at build time).
pb::RunConfig PaperConfig();

/// Converts and validates the episode part (vessel, controller, scenario, disturbance,
/// integrator, cost). Empty fields keep the paper's values.
Expected<sim::EpisodeSpec> ToEpisodeSpec(const pb::RunConfig& config, const std::string& source);

/// The run's scenarios: the config's own `scenario`/`disturbance` when `cases` is empty, else one
/// per case, each case's empty fields taken from the run's. Validated like ToEpisodeSpec, with
/// messages that name the case ("cases[1] (sea state 4): scenario.t_final_s = 0: must be > 0").
Expected<std::vector<ScenarioSpec>> ToScenarios(const pb::RunConfig& config,
                                                const std::string& source);

/// The warning for a config whose sea-state loads use the supply vessel's particulars although
/// its M or D are not the paper's (issue 16): "" when the loads and the vessel agree (no sea
/// state, vessel.particulars given, or the paper's M and D). ToScenarios logs it.
std::string ParticularsWarning(const pb::RunConfig& config, const std::string& source);

/// Converts and validates the search space against the controller's needs.
Expected<std::vector<SearchParameter>> ToSearchSpace(const pb::RunConfig& config,
                                                     const std::string& source);

/// A stable 64-bit hash (FNV-1a) of the serialised config: workers and tasks name a spec by it.
uint64_t ConfigHash(const pb::RunConfig& config);

/// The config's scoring, validated as MakeRunSetup validates it.
Expected<Scoring> ToScoring(const pb::RunConfig& config, const std::string& source);

/// Converts the optimizer message into swarm options (unset fields keep the paper's defaults,
/// bounds and topology the measured ones above). Refuses a topology the MATLAB variant cannot
/// have. Precondition: CheckConfigValues passed (MakeRunSetup checks it first).
Expected<pso::SwarmOptions> ToSwarmOptions(const pb::Optimizer& optimizer);

/// The multi-objective PSO's options from the same message (archive_size, mutation_rate, and the
/// shared swarm_size, inertia, c1, c2, max_iterations, seed).
pso::MopsoOptions ToMopsoOptions(const pb::Optimizer& optimizer);

/// Validates everything a run needs: episode, search space (at least one parameter), optimiser.
Expected<RunSetup> MakeRunSetup(pb::RunConfig config, const std::string& source,
                                std::optional<uint64_t> seed_override);

}  // namespace dptune
