#pragma once
/// Ask/tell particle-swarm optimiser over a box (minimisation). DDS-free, ship-free, clock-free:
/// the caller evaluates the candidates and passes the elapsed wall time.
///
/// Typical loop:
///   auto swarm = Swarm::Create(bounds, options);       // check swarm.ok()
///   while (swarm->CheckStop(elapsed_s) == StopReason::kNone) {
///     const auto& candidates = swarm->Ask();
///     costs = Evaluate(candidates);                      // one cost per candidate, same order
///     swarm->Tell(costs);
///   }
///   swarm->best_position(), swarm->best_cost()
///
/// Random numbers are drawn from one std::mt19937_64 seeded with options.seed, as
/// (engine() >> 11) * 2^-53, in this fixed order:
///  - Create: for each particle without an initial point (in index order), for each dimension, one
///    draw for the position lo + u (hi - lo); then, if initial_velocity is kUniform, for each
///    particle, for each dimension, one draw for the velocity (2u - 1)(hi - lo).
///  - Tell (the move to the next generation): kMatlab, and kGlobalBest with Topology::kRandom,
///    first draw every particle's neighbourhood (particle 0 first; N - 1 draws each, a partial
///    Fisher-Yates shuffle of the other particles); then, for both variants, for each particle,
///    for each dimension, r1 then r2, and with BoundHandling::kRandomBack one more draw u right
///    after them when that coordinate left the box.
/// The same bounds, options and seed therefore give a bit-identical sequence of Ask() results.
///
/// Bounds: a coordinate that leaves the box after x <- x + v is handled by
/// options.bound_handling:
///  - kClamp (MATLAB's rule, the default): x is set to the bound and that velocity component to 0;
///  - kReflect: x is mirrored across the bound it crossed, as often as it takes to land inside
///    (with t = (x - lo) mod 2(hi - lo): x = lo + t if t <= hi - lo, else x = lo + 2(hi - lo) - t,
///    and then the velocity component is negated), so the box behaves like a mirror hall;
///  - kRandomBack: x is set to the bound and v to -u v, u uniform in [0, 1).
/// The velocity kept is the one that produced the move, so the next move starts from it.
///
/// Topologies of kGlobalBest (options.topology): kGlobal uses the global best as g; kRing the best
/// personal best among particles i - 1, i, i + 1 (ties: i, then i - 1, then i + 1); kRandom a
/// neighbourhood drawn as kMatlab draws it, of the fixed size max(2, floor(n * fraction)).
///
/// Non-finite costs (NaN, +inf, -inf) count as +inf: they never become a personal or global
/// best. A particle without a personal best gets no self term (p - x taken as 0); without a
/// (neighbourhood) best there is no social term; the swarm then moves by inertia alone.
///
/// kMatlab, as documented for MATLAB particleswarm ("Particle Swarm Optimization Algorithm") and
/// as its pswcore code does it:
///  - minimum neighbourhood size m = max(2, floor(swarm_size * min_neighbors_fraction)); the
///    neighbourhood size N starts at m, the inertia W at inertia_max (at inertia_min if the range
///    is negative), the stall counter c at 0;
///  - each move (every iteration, not only on stall) particle i draws N - 1 distinct other
///    particles; with itself they form its neighbourhood; g is the personal best of the
///    neighbourhood member with the lowest personal-best cost (ties: itself, then draw order);
///  - v <- W v + c1 u1 (p - x) + c2 u2 (g - x); x <- x + v; bounds as above;
///  - after each generation but the initial one: if the global best improved (to a finite value),
///    c = max(0, c - 1) and N = m, else c = c + 1 and N = min(N + m, swarm_size); then
///    if c < 2, W = 2W; if c > 5, W = W/2; W is clamped to [inertia_min, inertia_max]. (MATLAB's
///    code applies the W rule after both branches; its documentation lists it under the improved
///    branch only. We follow the code.)
///  - options.inertia is ignored; c1, c2 are MATLAB's SelfAdjustmentWeight and
///    SocialAdjustmentWeight (MATLAB's defaults are 1.49; ours are the paper's 1.494).

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "common/status.hpp"
#include "coordinator/pso/options.hpp"
#include "coordinator/pso/rng.hpp"
#include "coordinator/pso/swarm_state.hpp"

namespace dptune::pso {

/// Why a run should stop; kNone = keep going.
enum class StopReason { kNone, kMaxIterations, kStall, kWallTime, kTargetCost };

/// "none", "max_iterations", "stall", "wall_time", "target_cost".
std::string_view ToString(StopReason reason);

/// Swarm::CheckStop's rules on any (iteration, best cost, history): Islands applies them to its
/// combined history.
StopReason CheckStopRules(const SwarmOptions& options, int iteration, double best_cost,
                          std::span<const IterationRecord> history, double elapsed_s);

class Swarm {
 public:
  /// Validates bounds and options (SwarmOptions::Validate) and draws the initial swarm.
  static Expected<Swarm> Create(Bounds bounds, SwarmOptions options);

  /// Continues from a checkpoint taken with State(). Fails with InvalidArgument if the options or
  /// bounds are invalid, or the state does not fit them (dimension, swarm size, variant, sizes,
  /// positions outside the box, unreadable RNG state).
  static Expected<Swarm> Restore(Bounds bounds, SwarmOptions options, const SwarmState& state);

  /// The current generation's candidates: swarm_size positions inside the box (the first
  /// generation is the initial swarm). Valid until the next Tell().
  const std::vector<std::vector<double>>& Ask() const { return positions_; }

  /// Takes one cost per candidate of Ask(), in the same order (precondition, checked: exactly
  /// swarm_size costs). Updates personal and global bests, the stall bookkeeping, the history and
  /// the iteration, then moves the particles to the next generation.
  void Tell(std::span<const double> costs);

  /// Checks the stopping rules, in this order (the first that holds is returned):
  ///  1. kMaxIterations: iteration() >= max_iterations;
  ///  2. kWallTime: max_wall_time_s > 0 and elapsed_s > max_wall_time_s;
  ///  3. kTargetCost: target_cost set and best_cost() <= *target_cost;
  ///  4. kStall: MATLAB particleswarm's rule (below).
  /// (MATLAB's order, without its stall-time and output-function rules.) Before the first Tell()
  /// it returns kNone. `elapsed_s` is the wall time of the run so far, measured by the caller, so
  /// the swarm itself never reads a clock.
  ///
  /// Stall rule. MATLAB documents "the relative change in the best objective function value over
  /// the last MaxStallIterations iterations is less than FunctionTolerance"; its code keeps a
  /// window of the best values of its last S = MaxStallIterations iterations, where the initial
  /// swarm is its iteration 0 and is not in the window, checks only once its iteration count
  /// exceeds S, and computes |oldest - newest| / max(1, |newest|) <= FunctionTolerance (so it is an
  /// absolute change when |best| < 1). In our count (iteration() = generations evaluated, the
  /// initial one included; h[g] = history()[g].best_cost) this is: with k = iteration(),
  ///   k >= S + 2  and  (h[k - S] - h[k - 1]) / max(1, |h[k - 1]|) <= function_tolerance,
  /// i.e. the change across the last S values of h, spanning S - 1 generations. While the best
  /// is +inf the rule never fires.
  StopReason CheckStop(double elapsed_s) const;

  /// A migrant (Islands): a position with its finite cost, found elsewhere. It replaces the
  /// personal best of the particle whose personal best is worst (the lowest index among equals)
  /// if it is better than that, and becomes the global best if it is better than that; positions
  /// and velocities are kept, so it pulls from the next move on. No random draw. A non-finite
  /// cost or a position of the wrong size is ignored.
  void Receive(std::span<const double> position, double cost);

  /// Each particle's personal best cost (+inf before its first finite one), in Ask() order. A
  /// candidate's cost changes the swarm only if it is below its particle's entry (Tell compares
  /// nothing else; Receive replaces personal bests, never the candidates' costs): a candidate known
  /// to cost at least that may be told +inf instead, and the swarm's path stays the same bit for
  /// bit (exact pruning, docs/pruning.md). Only `history().mean_cost` then differs (it is over the
  /// finite costs told).
  const std::vector<double>& personal_best_costs() const { return personal_best_costs_; }
  /// Whether candidate i (Ask()[i]) is its particle's personal-best position, bit for bit, and
  /// that best has a finite cost. A deterministic objective then gives the candidate exactly
  /// personal_best_costs()[i], which Tell does not count as better: whatever it costs, it changes
  /// nothing (a clamped swarm at a corner of the box sits there; docs/pruning.md).
  bool AtPersonalBest(std::size_t i) const;

  /// Number of Tell() calls so far.
  int iteration() const { return iteration_; }
  /// Best finite cost so far, +inf if none.
  double best_cost() const { return best_cost_; }
  /// Position of best_cost(); empty if has_best() is false.
  const std::vector<double>& best_position() const { return best_position_; }
  bool has_best() const { return !best_position_.empty(); }
  /// Tell() calls since the global best last improved (since the start if it never did).
  int stall_iterations() const { return iteration_ - last_improvement_; }
  /// One record per Tell(), oldest first.
  const std::vector<IterationRecord>& history() const { return history_; }

  /// kMatlab adaptive state (kGlobalBest: inertia() is options.inertia and the others are unused).
  double inertia() const { return inertia_; }
  int neighborhood_size() const { return neighborhood_size_; }

  const Bounds& bounds() const { return bounds_; }
  const SwarmOptions& options() const { return options_; }

  /// A checkpoint: everything needed to continue bit-for-bit (see Restore).
  SwarmState State() const;

 private:
  Swarm(Bounds bounds, SwarmOptions options);

  int dimension() const { return bounds_.dimension(); }
  int MinNeighborhoodSize() const;
  void UpdateAdaptiveParameters(bool improved);
  void DrawNeighborhoodBests();
  void RingNeighborhoodBests();
  /// The new (x, v) of one coordinate after x + v left [lo, hi] (options.bound_handling).
  void HandleBound(double lo, double hi, double& x, double& v);
  void Move();

  Bounds bounds_;
  SwarmOptions options_;
  Rng rng_;

  std::vector<std::vector<double>> positions_;
  std::vector<std::vector<double>> velocities_;
  std::vector<std::vector<double>> personal_best_positions_;
  std::vector<double> personal_best_costs_;
  std::vector<double> best_position_;
  double best_cost_;
  int iteration_ = 0;
  int last_improvement_ = 0;
  double inertia_ = 0.0;
  int adaptive_counter_ = 0;
  int neighborhood_size_ = 0;
  std::vector<IterationRecord> history_;

  // Scratch for the kMatlab move, not part of the state: index of each particle's neighbourhood
  // best, and the candidate list of the partial shuffle.
  std::vector<int> neighbor_best_;
  std::vector<int> others_;
};

}  // namespace dptune::pso
