#pragma once
/// Options of the particle-swarm optimiser (coordinator/pso). Plain structs; the protobuf config
/// (idl/config.proto, message Optimizer) is parsed into them at the edge.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/status.hpp"

namespace dptune::pso {

/// The search box: lower[i] <= x[i] <= upper[i]. Both vectors have one entry per parameter.
struct Bounds {
  std::vector<double> lower;
  std::vector<double> upper;

  int dimension() const { return static_cast<int>(lower.size()); }
};

/// Which velocity rule the swarm uses.
enum class Variant {
  /// Global-best PSO with constant inertia (the paper's Eqs. 19-20):
  /// v <- w v + c1 r1 (p_best - x) + c2 r2 (g_best - x),  x <- x + v.
  kGlobalBest,
  /// MATLAB particleswarm's default algorithm: random neighbourhoods whose size adapts and an
  /// adaptive inertia in [inertia_min, inertia_max] (see swarm.hpp for the rules as implemented).
  kMatlab,
};

/// What happens to a coordinate that leaves the box after x <- x + v (see swarm.hpp for the rules
/// and their random draws).
enum class BoundHandling {
  /// Put it on the bound and zero that velocity component: MATLAB particleswarm's rule and the
  /// paper's behaviour. A particle whose position, personal best and (neighbourhood) best all sit
  /// on a bound never leaves it again in that dimension.
  kClamp,
  /// Mirror it back into the box across the bound it crossed (folded as often as needed) and
  /// reverse that velocity component once per mirror.
  kReflect,
  /// Put it on the bound, like kClamp, but turn that velocity component back into the box with a
  /// random fraction of its size: v <- -u v, u uniform in [0, 1). The particle can leave the bound
  /// on its next move.
  kRandomBack,
};

/// Whose best a particle of the kGlobalBest variant is drawn towards (the social term).
enum class Topology {
  /// The whole swarm's best: the paper's Eqs. (19)-(20).
  kGlobal,
  /// Ring (lbest): the best personal best of particle i and its index neighbours i - 1 and i + 1
  /// (modulo swarm_size).
  kRing,
  /// Fixed-size random neighbourhoods, drawn anew every move as kMatlab draws its own, of size
  /// max(2, floor(swarm_size * min_neighbors_fraction)).
  kRandom,
};

/// How the initial velocities are drawn.
enum class InitialVelocity {
  /// Uniform in [-(hi - lo), hi - lo) per dimension: MATLAB particleswarm's choice (its
  /// InitialSwarmSpan is infinite for a finite box, so the span is hi - lo).
  kUniform,
  /// All zero.
  kZero,
};

/// Limits every swarm option is checked against (SwarmOptions::Validate).
inline constexpr int kMaxSwarmSize = 65536;
inline constexpr int kMaxIterationCount = 10'000'000;
inline constexpr double kMaxWeight = 10.0;  ///< |inertia|, c1, c2

/// Options of a Swarm. The defaults are the paper's set-up (Ryalat et al. 2020) and MATLAB's
/// defaults where the paper says nothing.
struct SwarmOptions {
  Variant variant = Variant::kGlobalBest;
  int swarm_size = 30;
  /// Constant inertia w of kGlobalBest (kMatlab adapts its own inertia and ignores this).
  double inertia = 0.729;
  double c1 = 1.494;  ///< self (cognitive) weight
  double c2 = 1.494;  ///< social weight
  /// Largest number of generations evaluated, i.e. of Tell() calls, the initial swarm included
  /// (MATLAB's MaxIterations does not count its initial swarm: MaxIterations = m evaluates
  /// m + 1 generations, as max_iterations = m + 1 here).
  int max_iterations = 500;
  /// Stall rule tolerance on the relative change of the best cost (see Swarm::CheckStop).
  double function_tolerance = 1e-6;
  int max_stall_iterations = 20;
  /// Wall-time limit in seconds; 0 means none.
  double max_wall_time_s = 0.0;
  /// Stop as soon as the best cost is <= this value.
  std::optional<double> target_cost;
  /// Seed of the swarm's own random engine (there is no global random state).
  std::uint64_t seed = 1;
  InitialVelocity initial_velocity = InitialVelocity::kUniform;
  BoundHandling bound_handling = BoundHandling::kClamp;
  /// kGlobalBest only: kMatlab always uses its adaptive random neighbourhoods.
  Topology topology = Topology::kGlobal;
  /// Like MATLAB's InitialSwarmMatrix: particle i < initial_points.size() starts at
  /// initial_points[i]; the others start uniformly at random in the box.
  std::vector<std::vector<double>> initial_points;
  /// kMatlab: smallest neighbourhood = max(2, floor(swarm_size * min_neighbors_fraction)).
  double min_neighbors_fraction = 0.25;
  /// kMatlab: range of the adaptive inertia (MATLAB's InertiaRange).
  double inertia_min = 0.1;
  double inertia_max = 1.1;

  /// Checks the options against the search box. `names`, if given, holds the parameter names
  /// (config `search[i].name`) used in messages. Returns InvalidArgument naming the option with
  /// its config spelling, its value and the rule it breaks, e.g.
  /// "optimizer.swarm_size = 1: must be >= 2" or "search[1] (kq2): lower 5 must be < upper 3".
  Status Validate(const Bounds& bounds, std::span<const std::string> names = {}) const;
};

}  // namespace dptune::pso
