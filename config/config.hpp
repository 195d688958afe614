#pragma once
/// The plain structs a config becomes (its search space, its scenarios, what the report reads of a
/// results directory's config), and the rules on gains typed by a user. No protobuf type here:
/// the parsing and conversion that see idl/config.proto are config/config_proto.hpp, inside the
/// config layer; the rest of the house takes RunSetup (config/run_setup.hpp) and these. Every
/// rule violation is reported as "<source>: <field> = <value>: <rule>" (exit code 2).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.hpp"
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

/// The embedded text of configs/paper.textproto (the config `dptune` runs without -c).
std::string_view PaperConfigText();

/// One scenario of a run: its name, the episode it defines, its weight (WEIGHTED_SUM).
struct ScenarioSpec {
  std::string name;
  sim::EpisodeSpec episode;
  double weight = 1.0;
};

/// Validates gain values about to be simulated (e.g. from --gains): finite and > 0 where the
/// controller needs a positive-definite matrix.
Status ValidateGains(const sim::ControllerParams& controller, const std::string& source);

/// Parses "kq1=10,kq2=10,kq3=4.125" and applies it to `gains`.
/// `names`, when given, receives the gains set, in order.
Status ApplyGainAssignments(std::string_view text, sim::ControllerGains& gains,
                            std::vector<std::string>* names = nullptr);

/// What a results directory's config.textproto tells a reader of the run (the report), as far as
/// the file goes: its episode when ToEpisodeSpec accepts it, its search ranges and iteration limit
/// as written (unvalidated: the report shows them beside the results).
struct ConfigSummary {
  std::optional<sim::EpisodeSpec> episode;
  std::vector<SearchParameter> search;
  int max_iterations = 0;  ///< optimizer.max_iterations; 0 when unset
};

/// Parses `text` (ParseConfigText's refusals) and summarises it.
Expected<ConfigSummary> SummariseConfig(std::string_view text, const std::string& source);

}  // namespace dptune
