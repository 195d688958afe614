#include "coordinator/pso/islands.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "common/check.hpp"

namespace dptune::pso {
namespace {

constexpr int kMaxIslands = 4096;
/// K x swarm_size candidates per iteration are held in memory several times over (positions,
/// velocities, personal bests, the batch): 2^20 particles of 12 gains is ~0.5 GB; more is refused.
constexpr long long kMaxParticles = 1 << 20;

}  // namespace

Status IslandOptions::Validate(int swarm_size) const {
  if (islands < 1 || islands > kMaxIslands) {
    return InvalidArgument("optimizer.islands = " + std::to_string(islands) + ": must be in [1, " +
                           std::to_string(kMaxIslands) + "]");
  }
  if (migration_interval < 1) {
    return InvalidArgument("optimizer.migration_interval = " + std::to_string(migration_interval) +
                           ": must be >= 1");
  }
  if (static_cast<long long>(islands) * swarm_size > kMaxParticles) {
    return InvalidArgument("optimizer.islands = " + std::to_string(islands) +
                           ": islands x swarm_size = " +
                           std::to_string(static_cast<long long>(islands) * swarm_size) +
                           " particles: must be at most " + std::to_string(kMaxParticles));
  }
  return Status::Ok();
}

std::uint64_t IslandSeed(std::uint64_t seed, int island) {
  // SplitMix64's output function (Steele, Lea and Flood 2014) at seed + island x its gamma.
  std::uint64_t z = seed + static_cast<std::uint64_t>(island) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {

// Island j's options: the run's, with island j's seed.
SwarmOptions IslandOptionsOf(const SwarmOptions& options, int j) {
  SwarmOptions own = options;
  if (j > 0) own.seed = IslandSeed(options.seed, j);
  return own;
}

}  // namespace

Islands::Islands(std::vector<Swarm> swarms, IslandOptions options)
    : swarms_(std::move(swarms)), options_(options) {
  Gather();
  RebuildHistory();
}

Expected<Islands> Islands::Create(const Bounds& bounds, const SwarmOptions& options,
                                  const IslandOptions& islands) {
  if (Status s = islands.Validate(options.swarm_size); !s.ok()) return s;
  std::vector<Swarm> swarms;
  for (int j = 0; j < islands.islands; ++j) {
    auto swarm = Swarm::Create(bounds, IslandOptionsOf(options, j));
    if (!swarm.ok()) return swarm.status();
    swarms.push_back(std::move(*swarm));
  }
  return Islands(std::move(swarms), islands);
}

Expected<Islands> Islands::Restore(const Bounds& bounds, const SwarmOptions& options,
                                   const IslandOptions& islands,
                                   std::span<const SwarmState> states) {
  if (Status s = islands.Validate(options.swarm_size); !s.ok()) return s;
  if (states.size() != static_cast<std::size_t>(islands.islands)) {
    return InvalidArgument("swarm checkpoint: " + std::to_string(states.size()) +
                           " island state(s): optimizer.islands = " +
                           std::to_string(islands.islands));
  }
  std::vector<Swarm> swarms;
  for (int j = 0; j < islands.islands; ++j) {
    auto swarm = Swarm::Restore(bounds, IslandOptionsOf(options, j),
                                states[static_cast<std::size_t>(j)]);
    if (!swarm.ok()) {
      return islands.islands == 1 ? swarm.status()
                                  : swarm.status().WithContext("island " + std::to_string(j));
    }
    if (!swarms.empty() && swarm->iteration() != swarms.front().iteration()) {
      return InvalidArgument("swarm checkpoint: island " + std::to_string(j) + " is at iteration " +
                             std::to_string(swarm->iteration()) + ", island 0 at " +
                             std::to_string(swarms.front().iteration()) +
                             ": islands advance in lock-step");
    }
    swarms.push_back(std::move(*swarm));
  }
  return Islands(std::move(swarms), islands);
}

void Islands::Gather() {
  candidates_.clear();
  if (swarms_.size() == 1) return;  // Ask() hands out the one swarm's own candidates
  for (const Swarm& swarm : swarms_) {
    candidates_.insert(candidates_.end(), swarm.Ask().begin(), swarm.Ask().end());
  }
}

IterationRecord Islands::CombinedRecord(int g) const {
  IterationRecord record{std::numeric_limits<double>::infinity(), 0.0};
  double sum = 0.0;
  int finite = 0;
  for (const Swarm& swarm : swarms_) {
    const IterationRecord& own = swarm.history()[static_cast<std::size_t>(g)];
    record.best_cost = std::min(record.best_cost, own.best_cost);
    if (!std::isnan(own.mean_cost)) {
      sum += own.mean_cost;
      ++finite;
    }
  }
  // One island: its own mean, bit for bit (x / 1 == x).
  record.mean_cost = finite > 0 ? sum / finite : std::numeric_limits<double>::quiet_NaN();
  return record;
}

void Islands::RebuildHistory() {
  history_.clear();
  for (int g = 0; g < iteration(); ++g) history_.push_back(CombinedRecord(g));
}

std::vector<double> Islands::PersonalBestCosts() const {
  std::vector<double> out;
  out.reserve(Ask().size());
  for (const Swarm& swarm : swarms_) {
    out.insert(out.end(), swarm.personal_best_costs().begin(), swarm.personal_best_costs().end());
  }
  return out;
}

std::vector<bool> Islands::AtPersonalBest() const {
  std::vector<bool> out;
  out.reserve(Ask().size());
  for (const Swarm& swarm : swarms_) {
    for (std::size_t i = 0; i < swarm.Ask().size(); ++i) out.push_back(swarm.AtPersonalBest(i));
  }
  return out;
}

void Islands::Tell(std::span<const double> costs) {
  DPTUNE_CHECK(costs.size() == Ask().size());
  std::size_t offset = 0;
  for (Swarm& swarm : swarms_) {
    const std::size_t n = swarm.Ask().size();
    swarm.Tell(costs.subspan(offset, n));
    offset += n;
  }
  const int k = count();
  if (k > 1 && iteration() % options_.migration_interval == 0) {
    // Everyone sends the best it had before this round, so the order of delivery does not matter.
    std::vector<std::pair<std::vector<double>, double>> sent;
    for (const Swarm& swarm : swarms_) sent.emplace_back(swarm.best_position(), swarm.best_cost());
    for (int j = 0; j < k; ++j) {
      const auto& [position, cost] = sent[static_cast<std::size_t>((j - 1 + k) % k)];
      swarms_[static_cast<std::size_t>(j)].Receive(position, cost);
    }
  }
  Gather();
  history_.push_back(CombinedRecord(iteration() - 1));
}

int Islands::BestIsland() const {
  int best = 0;
  for (int j = 1; j < count(); ++j) {
    if (swarms_[static_cast<std::size_t>(j)].best_cost() <
        swarms_[static_cast<std::size_t>(best)].best_cost()) {
      best = j;
    }
  }
  return best;
}

double Islands::best_cost() const { return island(BestIsland()).best_cost(); }

const std::vector<double>& Islands::best_position() const {
  return island(BestIsland()).best_position();
}

StopReason Islands::CheckStop(double elapsed_s) const {
  return CheckStopRules(swarms_.front().options(), iteration(), best_cost(), history_, elapsed_s);
}

}  // namespace dptune::pso
