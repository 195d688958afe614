#include "coordinator/pso/pareto.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "common/check.hpp"
#include "coordinator/pso/state_checks.hpp"

namespace dptune::pso {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool AllFinite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

Status BadState(const std::string& what) { return InvalidArgument("MOPSO checkpoint: " + what); }

}  // namespace

bool Dominates(std::span<const double> a, std::span<const double> b) {
  DPTUNE_CHECK(a.size() == b.size());
  bool better = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    if (a[i] < b[i]) better = true;
  }
  return better;
}

bool ParetoArchive::Insert(ParetoPoint p) {
  if (!AllFinite(p.objectives)) return false;
  for (const ParetoPoint& q : points_) {
    if (Dominates(q.objectives, p.objectives) || q.objectives == p.objectives) return false;
  }
  std::erase_if(points_, [&](const ParetoPoint& q) { return Dominates(p.objectives, q.objectives); });
  points_.push_back(std::move(p));
  if (points_.size() > capacity_) {
    const std::vector<double> crowding = CrowdingDistances();
    const auto most_crowded = std::min_element(crowding.begin(), crowding.end()) - crowding.begin();
    points_.erase(points_.begin() + most_crowded);
  }
  return true;
}

Expected<ParetoArchive> ParetoArchive::FromPoints(std::size_t capacity,
                                                  std::vector<ParetoPoint> points) {
  if (points.size() > capacity) {
    return InvalidArgument("archive has " + std::to_string(points.size()) +
                           " points: more than its capacity " + std::to_string(capacity));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!AllFinite(points[i].objectives)) {
      return InvalidArgument("archive point " + std::to_string(i) + " has a non-finite objective");
    }
    for (std::size_t j = 0; j < i; ++j) {
      const auto& a = points[i].objectives;
      const auto& b = points[j].objectives;
      if (a.size() != b.size() || a == b || Dominates(a, b) || Dominates(b, a)) {
        return InvalidArgument("archive points " + std::to_string(j) + " and " +
                               std::to_string(i) +
                               " are not mutually non-dominated (or differ in size)");
      }
    }
  }
  ParetoArchive archive(capacity);
  archive.points_ = std::move(points);
  return archive;
}

std::vector<double> ParetoArchive::CrowdingDistances() const {
  const std::size_t n = points_.size();
  std::vector<double> distance(n, 0.0);
  if (n == 0) return distance;
  const std::size_t m = points_[0].objectives.size();
  std::vector<std::size_t> order(n);
  for (std::size_t k = 0; k < m; ++k) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return points_[a].objectives[k] < points_[b].objectives[k];
    });
    const double lo = points_[order.front()].objectives[k];
    const double hi = points_[order.back()].objectives[k];
    distance[order.front()] = distance[order.back()] = kInf;
    if (!(hi > lo)) continue;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      distance[order[i]] +=
          (points_[order[i + 1]].objectives[k] - points_[order[i - 1]].objectives[k]) / (hi - lo);
    }
  }
  return distance;
}

const ParetoPoint& ParetoArchive::PickByWeights(std::span<const double> weights) const {
  DPTUNE_CHECK(!points_.empty());
  const std::size_t m = points_[0].objectives.size();
  DPTUNE_CHECK(weights.size() == m);
  std::vector<double> lo(m, kInf), hi(m, -kInf);
  for (const ParetoPoint& p : points_) {
    for (std::size_t k = 0; k < m; ++k) {
      lo[k] = std::min(lo[k], p.objectives[k]);
      hi[k] = std::max(hi[k], p.objectives[k]);
    }
  }
  std::size_t best = 0;
  double best_score = kInf;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    double score = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const double range = hi[k] - lo[k];
      score += weights[k] * (range > 0 ? (points_[i].objectives[k] - lo[k]) / range : 0.0);
    }
    if (score < best_score) {
      best_score = score;
      best = i;
    }
  }
  return points_[best];
}

Status MopsoOptions::Validate(const Bounds& bounds, int objectives) const {
  auto fail = [](const std::string& field, double value, const std::string& rule) {
    char text[64];
    std::snprintf(text, sizeof text, "%g", value);
    return InvalidArgument("optimizer." + field + " = " + text + ": " + rule);
  };
  if (objectives < 2) return fail("objectives", objectives, "a multi-objective run needs >= 2");
  if (archive_size < 1 || archive_size > kMaxSwarmSize) {
    return fail("archive_size", archive_size, "must be in [1, 65536]");
  }
  if (!(mutation_rate >= 0.0 && mutation_rate <= 1.0)) {
    return fail("mutation_rate", mutation_rate, "must be in [0, 1]");
  }
  SwarmOptions scalar;  // the box, size, weight and iteration rules are the same
  scalar.swarm_size = swarm_size;
  scalar.inertia = inertia;
  scalar.c1 = c1;
  scalar.c2 = c2;
  scalar.max_iterations = max_iterations;
  return scalar.Validate(bounds);
}

MultiObjectiveSwarm::MultiObjectiveSwarm(Bounds bounds, MopsoOptions options, int objectives)
    : bounds_(std::move(bounds)),
      options_(options),
      objectives_(objectives),
      rng_(options.seed),
      archive_(static_cast<std::size_t>(options.archive_size)) {}

Expected<MultiObjectiveSwarm> MultiObjectiveSwarm::Create(Bounds bounds, MopsoOptions options,
                                                          int objectives) {
  if (Status s = options.Validate(bounds, objectives); !s.ok()) return s;
  MultiObjectiveSwarm swarm(std::move(bounds), options, objectives);
  const int d = swarm.bounds_.dimension();
  for (int i = 0; i < options.swarm_size; ++i) {
    std::vector<double> x(d);
    for (int j = 0; j < d; ++j) {
      x[j] = swarm.bounds_.lower[j] +
             swarm.rng_.Uniform() * (swarm.bounds_.upper[j] - swarm.bounds_.lower[j]);
    }
    swarm.positions_.push_back(x);
    swarm.velocities_.emplace_back(d, 0.0);
    swarm.best_positions_.push_back(x);
    swarm.best_objectives_.emplace_back(objectives, kInf);
  }
  return swarm;
}

MopsoState MultiObjectiveSwarm::State() const {
  MopsoState state;
  state.objectives = objectives_;
  state.positions = positions_;
  state.velocities = velocities_;
  state.personal_best_positions = best_positions_;
  state.personal_best_objectives = best_objectives_;
  state.archive = archive_.points();
  state.iteration = iteration_;
  state.rng_state = rng_.SaveState();
  return state;
}

Expected<MultiObjectiveSwarm> MultiObjectiveSwarm::Restore(Bounds bounds, MopsoOptions options,
                                                           int objectives,
                                                           const MopsoState& state) {
  if (Status s = options.Validate(bounds, objectives); !s.ok()) return s;
  const auto n = static_cast<std::size_t>(options.swarm_size);
  const auto d = bounds.lower.size();
  const auto m = static_cast<std::size_t>(objectives);
  if (state.objectives != objectives) {
    return BadState(std::to_string(state.objectives) + " objectives do not match the " +
                    std::to_string(objectives) + " of cost.objectives");
  }
  if (Status s = CheckParticles("MOPSO checkpoint", bounds, options.swarm_size, state.positions,
                                state.velocities, state.personal_best_positions);
      !s.ok()) {
    return s;
  }
  if (state.personal_best_objectives.size() != n) {
    return BadState("personal_best_objectives has " +
                    std::to_string(state.personal_best_objectives.size()) +
                    " rows: must have one per particle (" + std::to_string(n) + ")");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double>& f = state.personal_best_objectives[i];
    const bool none_yet =
        std::all_of(f.begin(), f.end(), [](double x) { return x == kInf; });
    if (f.size() != m || !(AllFinite(f) || none_yet)) {
      return BadState("personal_best_objectives[" + std::to_string(i) + "] must be " +
                      std::to_string(m) + " finite values, or all +inf (no personal best yet)");
    }
  }
  for (std::size_t i = 0; i < state.archive.size(); ++i) {
    if (state.archive[i].position.size() != d || state.archive[i].objectives.size() != m ||
        !AllFinite(state.archive[i].position)) {
      return BadState("archive point " + std::to_string(i) + " must have " + std::to_string(d) +
                      " finite gains and " + std::to_string(m) + " objectives");
    }
  }
  auto archive = ParetoArchive::FromPoints(static_cast<std::size_t>(options.archive_size),
                                           state.archive);
  if (!archive.ok()) return BadState(archive.status().message());
  if (state.iteration < 0 || state.iteration > options.max_iterations) {
    return BadState("iteration " + std::to_string(state.iteration) + " must be in [0, " +
                    "optimizer.max_iterations = " + std::to_string(options.max_iterations) + "]");
  }
  MultiObjectiveSwarm swarm(std::move(bounds), options, objectives);
  if (!swarm.rng_.LoadState(state.rng_state)) return BadState("unreadable random-engine state");
  swarm.positions_ = state.positions;
  swarm.velocities_ = state.velocities;
  swarm.best_positions_ = state.personal_best_positions;
  swarm.best_objectives_ = state.personal_best_objectives;
  swarm.archive_ = std::move(*archive);
  swarm.iteration_ = state.iteration;
  // Not saved: a function of the archive's points and their order, recomputed here from them (every
  // Tell recomputes it before picking leaders, so it never carries over from before a restore).
  swarm.crowding_ = swarm.archive_.CrowdingDistances();
  return swarm;
}

const std::vector<double>& MultiObjectiveSwarm::SelectLeader() {
  // Binary tournament on crowding distance: the less crowded of two random archive members.
  const auto& points = archive_.points();
  const std::size_t a = rng_.UniformIndex(points.size());
  const std::size_t b = rng_.UniformIndex(points.size());
  return crowding_[a] >= crowding_[b] ? points[a].position : points[b].position;
}

void MultiObjectiveSwarm::Mutate(std::vector<double>& x) {
  // Coello et al. 2004: with a probability that decays over the run, one coordinate is moved
  // within a range that shrinks at the same rate.
  if (options_.mutation_rate <= 0.0) return;
  const double progress = static_cast<double>(iteration_) / options_.max_iterations;
  const double p = std::pow(1.0 - progress, 1.0 / options_.mutation_rate);
  if (rng_.Uniform() >= p) return;
  const auto j = rng_.UniformIndex(x.size());
  const double range = (bounds_.upper[j] - bounds_.lower[j]) * p;
  const double lo = std::max(bounds_.lower[j], x[j] - range);
  const double hi = std::min(bounds_.upper[j], x[j] + range);
  x[j] = lo + rng_.Uniform() * (hi - lo);
}

void MultiObjectiveSwarm::Tell(std::span<const std::vector<double>> objectives) {
  DPTUNE_CHECK(objectives.size() == positions_.size());
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    const std::vector<double>& f = objectives[i];
    DPTUNE_CHECK(f.size() == static_cast<std::size_t>(objectives_));
    if (!AllFinite(f)) continue;
    archive_.Insert({positions_[i], f});
    // Personal best: replace when dominated by the new point; when neither dominates, flip a coin.
    const bool replace = Dominates(f, best_objectives_[i]) ||
                         (!Dominates(best_objectives_[i], f) && rng_.Uniform() < 0.5);
    if (replace) {
      best_objectives_[i] = f;
      best_positions_[i] = positions_[i];
    }
  }
  ++iteration_;
  if (Done()) return;
  crowding_ = archive_.CrowdingDistances();
  const int d = bounds_.dimension();
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    std::vector<double>& x = positions_[i];
    std::vector<double>& v = velocities_[i];
    const bool has_leader = !archive_.empty();
    const std::vector<double> leader = has_leader ? SelectLeader() : x;
    const bool has_best = std::isfinite(best_objectives_[i][0]);
    for (int j = 0; j < d; ++j) {
      const double r1 = rng_.Uniform(), r2 = rng_.Uniform();
      v[j] = options_.inertia * v[j] +
             (has_best ? options_.c1 * r1 * (best_positions_[i][j] - x[j]) : 0.0) +
             options_.c2 * r2 * (leader[j] - x[j]);
      x[j] += v[j];
      if (x[j] < bounds_.lower[j] || x[j] > bounds_.upper[j]) {
        x[j] = std::clamp(x[j], bounds_.lower[j], bounds_.upper[j]);
        v[j] = 0.0;
      }
    }
    Mutate(x);
  }
}

}  // namespace dptune::pso
