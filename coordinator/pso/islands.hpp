#pragma once
/// Islands: K swarms of the same options advancing in lock-step, so that one run gives an
/// evaluator K x swarm_size candidates per iteration (one batch: a cluster's workers all get
/// work), with the best of each island sent to its ring neighbour every M iterations.
/// DDS-free, clock-free, like Swarm; K = 1 is exactly a Swarm (same bits, same history).
///
/// Rules:
///  - island j's seed: options.seed for j = 0, IslandSeed(options.seed, j) for j > 0;
///  - Ask(): the candidates of island 0, then island 1, ...; Tell(costs) splits them the same way;
///  - migration: after every Tell() whose iteration is a multiple of migration_interval, island j
///    receives island (j - 1 + K) mod K's global best, as it was before this round of migration
///    (Swarm::Receive); it takes effect from the next move on (this iteration's move is made);
///  - history: per iteration, the best over all islands and the mean of the islands' mean costs
///    (islands without a finite cost left out; with equal island sizes and all costs finite, the
///    mean of all costs);
///  - CheckStop: Swarm::CheckStop's rules applied to the islands' iteration, the combined best
///    and the combined history (the stall rule on the best over all islands).
#include <cstdint>
#include <span>
#include <vector>

#include "common/status.hpp"
#include "coordinator/pso/swarm.hpp"

namespace dptune::pso {

struct IslandOptions {
  int islands = 1;             ///< K >= 1
  int migration_interval = 10; ///< M >= 1 (unused when K = 1)

  /// "optimizer.islands = 0: must be in [1, 4096]" and the like.
  Status Validate(int swarm_size) const;
};

/// Island j's seed (j > 0): SplitMix64's output function at seed + j x 0x9E3779B97F4A7C15, a
/// fixed, documented derivation.
std::uint64_t IslandSeed(std::uint64_t seed, int island);

class Islands {
 public:
  static Expected<Islands> Create(const Bounds& bounds, const SwarmOptions& options,
                                  const IslandOptions& islands);
  /// From one SwarmState per island (island 0 first); the combined history is rebuilt from them.
  static Expected<Islands> Restore(const Bounds& bounds, const SwarmOptions& options,
                                   const IslandOptions& islands,
                                   std::span<const SwarmState> states);

  /// All islands' candidates, island 0 first. Valid until the next Tell().
  const std::vector<std::vector<double>>& Ask() const {
    return swarms_.size() == 1 ? swarms_.front().Ask() : candidates_;
  }
  /// One cost per candidate of Ask(), same order (checked).
  void Tell(std::span<const double> costs);
  /// Each candidate's particle's personal best cost, in Ask() order (Swarm::personal_best_costs:
  /// a candidate that cannot beat it changes nothing).
  std::vector<double> PersonalBestCosts() const;
  /// Swarm::AtPersonalBest of each candidate, in Ask() order.
  std::vector<bool> AtPersonalBest() const;
  StopReason CheckStop(double elapsed_s) const;

  int iteration() const { return swarms_.front().iteration(); }
  double best_cost() const;
  const std::vector<double>& best_position() const;
  bool has_best() const { return !best_position().empty(); }
  const std::vector<IterationRecord>& history() const { return history_; }

  int count() const { return static_cast<int>(swarms_.size()); }
  const Swarm& island(int j) const { return swarms_[static_cast<std::size_t>(j)]; }

 private:
  Islands(std::vector<Swarm> swarms, IslandOptions options);
  void Gather();
  void RebuildHistory();
  IterationRecord CombinedRecord(int g) const;
  /// The island holding the best cost (the lowest index among equals).
  int BestIsland() const;

  std::vector<Swarm> swarms_;
  IslandOptions options_;
  std::vector<std::vector<double>> candidates_;  ///< K > 1: every island's, island 0 first
  std::vector<IterationRecord> history_;
};

}  // namespace dptune::pso
