#include "config/run_setup.hpp"

#include <algorithm>
#include <initializer_list>
#include <utility>

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>

#include "common/field_error.hpp"  // AppendExactNumber
#include "config/config_proto.hpp"

namespace dptune {

namespace {

// The value `known` pairs with `value`, or `unset` (the *_UNSPECIFIED number: numbers the enum
// does not declare never get here, CheckConfigValues refused them).
template <typename Proto, typename Value>
Value Mapped(Proto value, Value unset, std::initializer_list<std::pair<Proto, Value>> known) {
  for (const auto& [p, v] : known) {
    if (p == value) return v;
  }
  return unset;
}

}  // namespace

Expected<pso::SwarmOptions> ToSwarmOptions(const pb::Optimizer& o) {
  using pso::BoundHandling;
  using pso::Topology;
  pso::SwarmOptions s;
  s.variant = Mapped(o.variant(), pso::Variant::kGlobalBest,
                     {{pb::GBEST, pso::Variant::kGlobalBest}, {pb::MATLAB, pso::Variant::kMatlab}});
  s.initial_velocity = Mapped(o.initial_velocity(), pso::InitialVelocity::kUniform,
                              {{pb::UNIFORM, pso::InitialVelocity::kUniform},
                               {pb::ZERO, pso::InitialVelocity::kZero}});
  s.bound_handling = Mapped(o.bounds(), kDefaultBoundHandling,
                            {{pb::CLAMP, BoundHandling::kClamp},
                             {pb::REFLECT, BoundHandling::kReflect},
                             {pb::RANDOM_BACK, BoundHandling::kRandomBack}});
  s.topology = Mapped(o.topology(), kDefaultTopology,
                      {{pb::GLOBAL, Topology::kGlobal},
                       {pb::RING, Topology::kRing},
                       {pb::RANDOM, Topology::kRandom}});
  if (s.variant == pso::Variant::kMatlab &&
      (o.topology() == pb::GLOBAL || o.topology() == pb::RING)) {
    return InvalidArgument("optimizer.topology = " + pb::Topology_Name(o.topology()) +
                           ": the MATLAB variant draws its own adaptive random neighbourhoods: "
                           "leave topology unset (or RANDOM), or use variant: GBEST");
  }
  if (o.has_swarm_size()) s.swarm_size = o.swarm_size();
  if (o.has_inertia()) s.inertia = o.inertia();
  if (o.has_c1()) s.c1 = o.c1();
  if (o.has_c2()) s.c2 = o.c2();
  if (o.has_max_iterations()) s.max_iterations = o.max_iterations();
  if (o.has_function_tolerance()) s.function_tolerance = o.function_tolerance();
  if (o.has_max_stall_iterations()) s.max_stall_iterations = o.max_stall_iterations();
  if (o.has_max_wall_time_s()) s.max_wall_time_s = o.max_wall_time_s();
  if (o.has_target_cost()) s.target_cost = o.target_cost();
  if (o.has_seed()) s.seed = o.seed();
  for (const pb::Point& p : o.initial_point()) {
    s.initial_points.emplace_back(p.value().begin(), p.value().end());
  }
  if (o.has_min_neighbors_fraction()) s.min_neighbors_fraction = o.min_neighbors_fraction();
  if (o.has_inertia_min()) s.inertia_min = o.inertia_min();
  if (o.has_inertia_max()) s.inertia_max = o.inertia_max();
  return s;
}

namespace {

Status ConvertCost(const pb::RunConfig& config, const std::string& source, RunSetup& setup) {
  const pb::Cost& cost = config.cost();
  if (cost.aggregation() == pb::MAX) setup.aggregation = Aggregation::kMax;
  if (cost.aggregation() == pb::WEIGHTED_SUM) setup.aggregation = Aggregation::kWeightedSum;
  if (cost.objectives_size() == 0) return Status::Ok();
  setup.objectives.clear();
  for (int i = 0; i < cost.objectives_size(); ++i) {
    Objective o = Objective::kIse;
    switch (cost.objectives(i)) {
      case pb::ISE:
        o = Objective::kIse;
        break;
      case pb::IAE:
        o = Objective::kIae;
        break;
      case pb::ITAE:
        o = Objective::kItae;
        break;
      case pb::EFFORT:
        o = Objective::kEffort;
        break;
      default:
        return InvalidArgument(source + ": cost.objectives[" + std::to_string(i) +
                               "]: must be ISE, IAE, ITAE or EFFORT");
    }
    if (std::find(setup.objectives.begin(), setup.objectives.end(), o) != setup.objectives.end()) {
      return InvalidArgument(source + ": cost.objectives[" + std::to_string(i) + "] = " +
                             std::string(ToString(o)) + ": listed twice");
    }
    setup.objectives.push_back(o);
  }
  return Status::Ok();
}

}  // namespace

pso::MopsoOptions ToMopsoOptions(const pb::Optimizer& o) {
  pso::MopsoOptions m;
  if (o.has_swarm_size()) m.swarm_size = o.swarm_size();
  if (o.has_inertia()) m.inertia = o.inertia();
  if (o.has_c1()) m.c1 = o.c1();
  if (o.has_c2()) m.c2 = o.c2();
  if (o.has_max_iterations()) m.max_iterations = o.max_iterations();
  if (o.has_archive_size()) m.archive_size = o.archive_size();
  if (o.has_mutation_rate()) m.mutation_rate = o.mutation_rate();
  if (o.has_seed()) m.seed = o.seed();
  return m;
}

Expected<Scoring> ToScoring(const pb::RunConfig& config, const std::string& source) {
  if (Status s = CheckConfigValues(config, source); !s.ok()) return s;
  auto scenarios = ToScenarios(config, source);
  if (!scenarios.ok()) return scenarios.status();
  RunSetup setup;
  if (Status s = ConvertCost(config, source, setup); !s.ok()) return s;
  Scoring scoring;
  google::protobuf::TextFormat::PrintToString(config, &scoring.config_text);
  scoring.scenarios = std::move(*scenarios);
  scoring.objectives = std::move(setup.objectives);
  scoring.aggregation = setup.aggregation;
  return scoring;
}

Expected<RunSetup> MakeRunSetup(pb::RunConfig config, const std::string& source,
                                std::optional<uint64_t> seed_override) {
  RunSetup setup;
  // A config built in code never passed the parser's check of enums and strings.
  if (Status s = CheckConfigValues(config, source); !s.ok()) return s;
  if (seed_override) config.mutable_optimizer()->set_seed(*seed_override);
  auto scenarios = ToScenarios(config, source);
  if (!scenarios.ok()) return scenarios.status();
  auto search = ToSearchSpace(config, source);
  if (!search.ok()) return search.status();
  if (search->empty()) {
    return InvalidArgument(source + ": search: no free gains: list at least one, e.g. "
                                    "search { name: \"kq1\" lower: 0.001 upper: 10 }, or run the "
                                    "config's own gains with `dptune simulate -c " + source + "`");
  }
  setup.scenarios = std::move(*scenarios);
  setup.episode = setup.scenarios.front().episode;
  if (Status s = ConvertCost(config, source, setup); !s.ok()) return s;
  setup.search = std::move(*search);
  for (const SearchParameter& p : setup.search) {
    setup.names.push_back(p.name);
    setup.bounds.lower.push_back(p.lower);
    setup.bounds.upper.push_back(p.upper);
  }
  auto swarm = ToSwarmOptions(config.optimizer());
  if (!swarm.ok()) return swarm.status().WithContext(source);
  setup.swarm = std::move(*swarm);
  if (Status s = setup.swarm.Validate(setup.bounds, setup.names); !s.ok()) {
    return s.WithContext(source);
  }
  const pb::Optimizer& optimizer = config.optimizer();
  if (optimizer.has_islands()) setup.islands.islands = optimizer.islands();
  if (optimizer.has_migration_interval()) {
    setup.islands.migration_interval = optimizer.migration_interval();
  }
  if (Status s = setup.islands.Validate(setup.swarm.swarm_size); !s.ok()) {
    return s.WithContext(source);
  }
  if (setup.multi_objective() && setup.islands.islands > 1) {
    return InvalidArgument(source + ": optimizer.islands = " +
                           std::to_string(setup.islands.islands) +
                           ": islands are for single-objective runs (cost.objectives lists " +
                           std::to_string(setup.objectives.size()) + ")");
  }
  if (setup.multi_objective() && config.constraint_size() > 0) {
    // Deb's rules rank candidates on one objective; MOPSO's archive would need constrained
    // domination, which is not built.
    return InvalidArgument(source + ": constraint: constraints are for single-objective runs "
                           "(cost.objectives lists " + std::to_string(setup.objectives.size()) +
                           "); for a Pareto front, make the demand an objective or a thruster limit");
  }
  if (setup.multi_objective()) {
    setup.mopso = ToMopsoOptions(config.optimizer());
    if (Status s = setup.mopso.Validate(setup.bounds, static_cast<int>(setup.objectives.size()));
        !s.ok()) {
      return s.WithContext(source);
    }
  }
  setup.cache = !config.optimizer().has_cache() || config.optimizer().cache();
  setup.prune = !config.optimizer().has_prune() || config.optimizer().prune();
  setup.config_hash = ConfigHash(config);
  google::protobuf::TextFormat::PrintToString(config, &setup.config_text);
  setup.config_bytes = config.SerializeAsString();
  setup.source = source;
  return setup;
}

namespace {

std::string Decimal(double v) {
  std::string text;
  AppendExactNumber(text, v);
  return text;
}

// The optimizer without its stop criteria: what must be equal for a resume.
pb::RunConfig WithoutStopCriteria(pb::RunConfig config) {
  pb::Optimizer& o = *config.mutable_optimizer();
  o.clear_max_iterations();
  o.clear_max_stall_iterations();
  o.clear_max_wall_time_s();
  o.clear_target_cost();
  return config;
}

}  // namespace

Expected<std::vector<StopCriterionChange>> StopCriteriaChanges(const RunSetup& before,
                                                               const RunSetup& after) {
  // Both set-ups were made from a valid config: their bytes parse.
  pb::RunConfig a, b;
  a.ParseFromString(before.config_bytes);
  b.ParseFromString(after.config_bytes);
  a = WithoutStopCriteria(std::move(a));
  b = WithoutStopCriteria(std::move(b));
  google::protobuf::util::MessageDifferencer differ;
  std::string report;
  differ.ReportDifferencesToString(&report);
  if (!differ.Compare(a, b)) {
    const std::string first = report.substr(0, report.find('\n'));
    return InvalidArgument(after.source + " differs from the run's own config in more than its "
                           "stop criteria (" + first + "); only optimizer.max_iterations, "
                           "max_stall_iterations, max_wall_time_s and target_cost may change "
                           "on resume");
  }
  std::vector<StopCriterionChange> changes;
  auto note = [&](const char* field, const std::string& from, const std::string& to) {
    if (from != to) changes.push_back({0, std::string("optimizer.") + field, from, to});
  };
  auto target = [](const std::optional<double>& t) {
    return t ? Decimal(*t) : std::string("none");
  };
  if (before.multi_objective()) {
    if (before.mopso.max_iterations != after.mopso.max_iterations) {
      return InvalidArgument(
          after.source + ": optimizer.max_iterations = " +
          std::to_string(after.mopso.max_iterations) + ", the run's own is " +
          std::to_string(before.mopso.max_iterations) +
          ": a multi-objective run's mutation decays over max_iterations, so a resumed run "
          "with another value would not be the run started with it; start a new run");
    }
  } else {
    note("max_iterations", std::to_string(before.swarm.max_iterations),
         std::to_string(after.swarm.max_iterations));
  }
  note("max_stall_iterations", std::to_string(before.swarm.max_stall_iterations),
       std::to_string(after.swarm.max_stall_iterations));
  note("max_wall_time_s", Decimal(before.swarm.max_wall_time_s),
       Decimal(after.swarm.max_wall_time_s));
  note("target_cost", target(before.swarm.target_cost), target(after.swarm.target_cost));
  return changes;
}

Expected<RunSetup> LoadRunSetup(const std::string& path, std::optional<uint64_t> seed_override) {
  if (path.empty()) return MakeRunSetup(PaperConfig(), "configs/paper.textproto", seed_override);
  auto config = LoadConfigFile(path);
  if (!config.ok()) return config.status();
  return MakeRunSetup(std::move(*config), path, seed_override);
}

Expected<RunSetup> ParseRunSetup(std::string_view text, const std::string& source,
                                 std::optional<uint64_t> seed_override) {
  auto config = ParseConfigText(text, source);
  if (!config.ok()) return config.status();
  return MakeRunSetup(std::move(*config), source, seed_override);
}

Expected<RunSetup> DecodeRunSetup(std::string_view bytes, const std::string& source) {
  pb::RunConfig config;
  if (!config.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return InvalidArgument(source + ": RunSpec config is not a serialised dptune.pb.RunConfig");
  }
  return MakeRunSetup(std::move(config), source, std::nullopt);
}

Expected<Scoring> LoadScoring(const std::string& path, std::string* source) {
  const std::string name = path.empty() ? "configs/paper.textproto" : path;
  if (source != nullptr) *source = name;
  auto config = path.empty() ? Expected<pb::RunConfig>(PaperConfig()) : LoadConfigFile(path);
  if (!config.ok()) return config.status();
  return ToScoring(*config, name);
}

Expected<Scoring> ParseScoring(std::string_view text, const std::string& source) {
  auto config = ParseConfigText(text, source);
  if (!config.ok()) return config.status();
  return ToScoring(*config, source);
}

std::vector<GainAtBound> GainsAtBounds(const RunSetup& setup, const std::vector<double>& position) {
  std::vector<GainAtBound> out;
  const size_t n = std::min({position.size(), setup.names.size(), setup.bounds.lower.size(),
                             setup.bounds.upper.size()});
  for (size_t i = 0; i < n; ++i) {
    const double lower = setup.bounds.lower[i], upper = setup.bounds.upper[i];
    const double tolerance = 1e-9 * (upper - lower);
    if (position[i] <= lower + tolerance) {
      out.push_back({setup.names[i], "lower"});
    } else if (position[i] >= upper - tolerance) {
      out.push_back({setup.names[i], "upper"});
    }
  }
  return out;
}

std::string AtBoundsAdvice(const std::vector<GainAtBound>& at_bounds) {
  if (at_bounds.empty()) return "";
  std::string which;
  for (const GainAtBound& g : at_bounds) {
    which += (which.empty() ? "" : ", ") + g.name + " (" + g.side + ")";
  }
  return std::to_string(at_bounds.size()) + " gain(s) ended on a bound of the search box: " +
         which +
         ". The box, not the physics, chose them: widen search[].lower/upper, or make large "
         "gains cost something (cost.objectives with effort, thruster limits, constraint "
         "entries); see "
         "docs/optimizer.md, \"Gains on the bounds\"";
}

}  // namespace dptune
