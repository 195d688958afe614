#pragma once
/// Loading and validating the run configuration (idl/config.proto, protobuf text format).
/// This is the edge: protobuf is parsed once here into the plain structs the core uses, and every
/// rule violation is reported as "<source>: <field> = <value>: <rule>" (exit code 2).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.hpp"
#include "config.pb.h"
#include "worker/sim/episode.hpp"

namespace dptune {

/// A free gain of the search space and its bounds.
struct SearchParameter {
  std::string name;  ///< kq1..kq3, kp1..kp3, ki1..ki3, c1..c3
  double lower = 0.0;
  double upper = 0.0;
};

/// The largest config file LoadConfigFile reads (the shipped ones are < 4 KiB).
inline constexpr std::size_t kMaxConfigBytes = 1 << 20;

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
/// The embedded text of configs/paper.textproto.
std::string_view PaperConfigText();

/// Converts and validates the episode part (vessel, controller, scenario, disturbance,
/// integrator, cost). Empty fields keep the paper's values.
Expected<sim::EpisodeSpec> ToEpisodeSpec(const pb::RunConfig& config, const std::string& source);

/// One scenario of a run: its name, the episode it defines, its weight (WEIGHTED_SUM).
struct ScenarioSpec {
  std::string name;
  sim::EpisodeSpec episode;
  double weight = 1.0;
};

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
/// The integral an episode's cost bound applies to (exact pruning): the first of cost.objectives,
/// ISE when it is empty. Precondition: CheckConfigValues passed.
sim::CostIntegral CostBoundIntegral(const pb::RunConfig& config);

Expected<std::vector<SearchParameter>> ToSearchSpace(const pb::RunConfig& config,
                                                     const std::string& source);

/// Validates gain values about to be simulated (e.g. from --gains): finite and > 0 where the
/// controller needs a positive-definite matrix.
Status ValidateGains(const sim::ControllerParams& controller, const std::string& source);

/// Parses "kq1=10,kq2=10,kq3=4.125" and applies it to `gains`.
/// `names`, when given, receives the gains set, in order.
Status ApplyGainAssignments(std::string_view text, sim::ControllerGains& gains,
                            std::vector<std::string>* names = nullptr);

/// A stable 64-bit hash (FNV-1a) of the serialised config: workers and tasks name a spec by it.
uint64_t ConfigHash(const pb::RunConfig& config);

}  // namespace dptune
