#include "coordinator/pso/swarm.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>

#include "common/check.hpp"
#include "coordinator/pso/state_checks.hpp"

namespace dptune::pso {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Status BadState(const std::string& what) { return InvalidArgument("swarm checkpoint: " + what); }


}  // namespace

std::string_view ToString(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "none";
    case StopReason::kMaxIterations:
      return "max_iterations";
    case StopReason::kStall:
      return "stall";
    case StopReason::kWallTime:
      return "wall_time";
    case StopReason::kTargetCost:
      return "target_cost";
  }
  return "unknown";
}

Swarm::Swarm(Bounds bounds, SwarmOptions options)
    : bounds_(std::move(bounds)),
      options_(std::move(options)),
      rng_(options_.seed),
      best_cost_(kInf) {
  const auto n = static_cast<std::size_t>(options_.swarm_size);
  const auto d = static_cast<std::size_t>(dimension());
  positions_.assign(n, std::vector<double>(d, 0.0));
  velocities_.assign(n, std::vector<double>(d, 0.0));
  personal_best_positions_.assign(n, std::vector<double>(d, 0.0));
  personal_best_costs_.assign(n, kInf);
  if (options_.variant == Variant::kMatlab) {
    // MATLAB: start at the largest-magnitude inertia of the range.
    inertia_ = options_.inertia_min >= 0.0 ? options_.inertia_max : options_.inertia_min;
    neighborhood_size_ = MinNeighborhoodSize();
  } else {
    inertia_ = options_.inertia;
    switch (options_.topology) {
      case Topology::kGlobal:
        neighborhood_size_ = options_.swarm_size;
        break;
      case Topology::kRing:
        neighborhood_size_ = std::min(3, options_.swarm_size);
        break;
      case Topology::kRandom:
        neighborhood_size_ = MinNeighborhoodSize();
        break;
    }
  }
  neighbor_best_.assign(n, -1);
  others_.assign(n - 1, 0);
}

int Swarm::MinNeighborhoodSize() const {
  const int m = static_cast<int>(
      std::floor(static_cast<double>(options_.swarm_size) * options_.min_neighbors_fraction));
  return std::clamp(m, 2, options_.swarm_size);
}

Expected<Swarm> Swarm::Create(Bounds bounds, SwarmOptions options) {
  if (Status status = options.Validate(bounds); !status.ok()) return status;
  Swarm swarm(std::move(bounds), std::move(options));
  const std::size_t d = static_cast<std::size_t>(swarm.dimension());
  const auto& lo = swarm.bounds_.lower;
  const auto& hi = swarm.bounds_.upper;
  const auto& initial = swarm.options_.initial_points;
  for (std::size_t i = 0; i < swarm.positions_.size(); ++i) {
    auto& x = swarm.positions_[i];
    if (i < initial.size()) {
      x = initial[i];
      continue;
    }
    for (std::size_t k = 0; k < d; ++k) {
      x[k] = std::min(hi[k], lo[k] + swarm.rng_.Uniform() * (hi[k] - lo[k]));
    }
  }
  if (swarm.options_.initial_velocity == InitialVelocity::kUniform) {
    for (auto& v : swarm.velocities_) {
      for (std::size_t k = 0; k < d; ++k) {
        v[k] = (2.0 * swarm.rng_.Uniform() - 1.0) * (hi[k] - lo[k]);
      }
    }
  }
  swarm.personal_best_positions_ = swarm.positions_;
  return swarm;
}

bool Swarm::AtPersonalBest(std::size_t i) const {
  DPTUNE_CHECK(i < positions_.size());
  if (!std::isfinite(personal_best_costs_[i])) return false;
  const std::vector<double>& x = positions_[i];
  const std::vector<double>& best = personal_best_positions_[i];
  // Bit patterns, not ==: 0.0 == -0.0, and gains of either sign of zero need not cost the same.
  return std::equal(x.begin(), x.end(), best.begin(), best.end(), [](double a, double b) {
    return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b);
  });
}

void Swarm::Tell(std::span<const double> costs) {
  DPTUNE_CHECK(costs.size() == positions_.size());
  ++iteration_;

  double sum = 0.0;
  int finite = 0;
  for (std::size_t i = 0; i < costs.size(); ++i) {
    const double cost = costs[i];
    if (!std::isfinite(cost)) continue;  // NaN and +-inf count as +inf: never a best
    sum += cost;
    ++finite;
    if (cost < personal_best_costs_[i]) {
      personal_best_costs_[i] = cost;
      personal_best_positions_[i] = positions_[i];
    }
  }
  bool improved = false;
  for (std::size_t i = 0; i < personal_best_costs_.size(); ++i) {
    if (personal_best_costs_[i] < best_cost_) {
      best_cost_ = personal_best_costs_[i];
      best_position_ = personal_best_positions_[i];
      improved = true;
    }
  }
  if (improved) last_improvement_ = iteration_;
  history_.push_back(
      {best_cost_, finite > 0 ? sum / finite : std::numeric_limits<double>::quiet_NaN()});

  // MATLAB adapts after each iteration of its loop, not after evaluating the initial swarm.
  if (options_.variant == Variant::kMatlab && iteration_ > 1) UpdateAdaptiveParameters(improved);
  Move();
}

void Swarm::UpdateAdaptiveParameters(bool improved) {
  const int m = MinNeighborhoodSize();
  if (improved) {
    adaptive_counter_ = std::max(0, adaptive_counter_ - 1);
    neighborhood_size_ = m;
  } else {
    ++adaptive_counter_;
    neighborhood_size_ = std::min(options_.swarm_size, neighborhood_size_ + m);
  }
  if (adaptive_counter_ < 2) {
    inertia_ = std::clamp(2.0 * inertia_, options_.inertia_min, options_.inertia_max);
  } else if (adaptive_counter_ > 5) {
    inertia_ = std::clamp(0.5 * inertia_, options_.inertia_min, options_.inertia_max);
  }
}

void Swarm::DrawNeighborhoodBests() {
  const int n = options_.swarm_size;
  const int picks = neighborhood_size_ - 1;  // neighbours besides the particle itself
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n - 1; ++k) others_[k] = k < i ? k : k + 1;
    int best = std::isfinite(personal_best_costs_[i]) ? i : -1;
    double best_cost = personal_best_costs_[i];
    for (int k = 0; k < picks; ++k) {
      const int j = k + static_cast<int>(rng_.UniformIndex(static_cast<std::size_t>(n - 1 - k)));
      std::swap(others_[k], others_[j]);
      const int neighbor = others_[k];
      if (personal_best_costs_[neighbor] < best_cost) {
        best_cost = personal_best_costs_[neighbor];
        best = neighbor;
      }
    }
    neighbor_best_[i] = best;
  }
}

void Swarm::RingNeighborhoodBests() {
  const int n = options_.swarm_size;
  for (int i = 0; i < n; ++i) {
    int best = std::isfinite(personal_best_costs_[i]) ? i : -1;
    double best_cost = personal_best_costs_[i];
    for (int neighbor : {(i + n - 1) % n, (i + 1) % n}) {
      if (personal_best_costs_[neighbor] < best_cost) {
        best_cost = personal_best_costs_[neighbor];
        best = neighbor;
      }
    }
    neighbor_best_[i] = best;
  }
}

void Swarm::HandleBound(double lo, double hi, double& x, double& v) {
  switch (options_.bound_handling) {
    case BoundHandling::kClamp:
      x = x < lo ? lo : hi;
      v = 0.0;
      return;
    case BoundHandling::kRandomBack:
      x = x < lo ? lo : hi;
      v = -rng_.Uniform() * v;
      return;
    case BoundHandling::kReflect: {
      const double width = hi - lo;
      double t = std::fmod(x - lo, 2.0 * width);
      if (t < 0.0) t += 2.0 * width;
      if (t <= width) {
        x = lo + t;  // an even number of mirrors: the velocity keeps its sign
      } else {
        x = lo + (2.0 * width - t);
        v = -v;
      }
      x = std::clamp(x, lo, hi);  // rounding of the fold
      return;
    }
  }
}

void Swarm::Move() {
  // Whose best is each particle's g: the global best, or neighbor_best_[i] (-1: none).
  const bool matlab = options_.variant == Variant::kMatlab;
  const bool neighborhoods = matlab || options_.topology != Topology::kGlobal;
  if (matlab || options_.topology == Topology::kRandom) {
    DrawNeighborhoodBests();
  } else if (options_.topology == Topology::kRing) {
    RingNeighborhoodBests();
  }
  const std::size_t d = static_cast<std::size_t>(dimension());
  const double w = inertia_;
  const double c1 = options_.c1;
  const double c2 = options_.c2;
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    auto& x = positions_[i];
    auto& v = velocities_[i];
    const std::vector<double>* p =
        std::isfinite(personal_best_costs_[i]) ? &personal_best_positions_[i] : nullptr;
    const std::vector<double>* g = nullptr;
    if (neighborhoods) {
      if (neighbor_best_[i] >= 0) g = &personal_best_positions_[neighbor_best_[i]];
    } else if (has_best()) {
      g = &best_position_;
    }
    for (std::size_t k = 0; k < d; ++k) {
      const double r1 = rng_.Uniform();
      const double r2 = rng_.Uniform();
      double new_v = w * v[k];
      if (p != nullptr) new_v += c1 * r1 * ((*p)[k] - x[k]);
      if (g != nullptr) new_v += c2 * r2 * ((*g)[k] - x[k]);
      if (!std::isfinite(new_v)) new_v = v[k];  // MATLAB ignores non-finite velocities
      double new_x = x[k] + new_v;
      if (new_x < bounds_.lower[k] || new_x > bounds_.upper[k]) {
        HandleBound(bounds_.lower[k], bounds_.upper[k], new_x, new_v);
      }
      x[k] = new_x;
      v[k] = new_v;
    }
  }
}

StopReason CheckStopRules(const SwarmOptions& options, int iteration, double best_cost,
                          std::span<const IterationRecord> history, double elapsed_s) {
  if (iteration == 0) return StopReason::kNone;
  if (iteration >= options.max_iterations) return StopReason::kMaxIterations;
  if (options.max_wall_time_s > 0.0 && elapsed_s > options.max_wall_time_s) {
    return StopReason::kWallTime;
  }
  if (options.target_cost.has_value() && best_cost <= *options.target_cost) {
    return StopReason::kTargetCost;
  }
  const int s = options.max_stall_iterations;
  const int k = iteration;
  if (k >= s + 2 && history.size() >= static_cast<std::size_t>(k)) {
    const double newest = history[static_cast<std::size_t>(k - 1)].best_cost;
    const double oldest = history[static_cast<std::size_t>(k - s)].best_cost;
    if (std::isfinite(newest) && std::isfinite(oldest)) {
      const double change = std::abs(oldest - newest) / std::max(1.0, std::abs(newest));
      if (change <= options.function_tolerance) return StopReason::kStall;
    }
  }
  return StopReason::kNone;
}

StopReason Swarm::CheckStop(double elapsed_s) const {
  return CheckStopRules(options_, iteration_, best_cost_, history_, elapsed_s);
}

void Swarm::Receive(std::span<const double> position, double cost) {
  if (!std::isfinite(cost) || position.size() != static_cast<std::size_t>(dimension())) return;
  std::size_t worst = 0;
  for (std::size_t i = 1; i < personal_best_costs_.size(); ++i) {
    if (personal_best_costs_[i] > personal_best_costs_[worst]) worst = i;
  }
  if (cost < personal_best_costs_[worst]) {
    personal_best_costs_[worst] = cost;
    personal_best_positions_[worst].assign(position.begin(), position.end());
  }
  if (cost < best_cost_) {
    best_cost_ = cost;
    best_position_.assign(position.begin(), position.end());
    last_improvement_ = iteration_;
  }
}

SwarmState Swarm::State() const {
  SwarmState state;
  state.variant = options_.variant;
  state.positions = positions_;
  state.velocities = velocities_;
  state.personal_best_positions = personal_best_positions_;
  state.personal_best_costs = personal_best_costs_;
  state.best_position = best_position_;
  state.best_cost = best_cost_;
  state.iteration = iteration_;
  state.last_improvement = last_improvement_;
  state.adaptive_inertia = inertia_;
  state.adaptive_counter = adaptive_counter_;
  state.neighborhood_size = neighborhood_size_;
  state.history = history_;
  state.rng_state = rng_.SaveState();
  return state;
}

Expected<Swarm> Swarm::Restore(Bounds bounds, SwarmOptions options, const SwarmState& state) {
  if (Status status = options.Validate(bounds); !status.ok()) return status;
  const auto n = static_cast<std::size_t>(options.swarm_size);
  const auto d = bounds.lower.size();
  if (state.variant != options.variant) {
    return BadState("was taken with a different optimizer.variant");
  }
  if (Status s = CheckParticles("swarm checkpoint", bounds, options.swarm_size, state.positions,
                                state.velocities, state.personal_best_positions);
      !s.ok()) {
    return s;
  }
  if (state.personal_best_costs.size() != n) {
    return BadState("personal_best_costs has " + std::to_string(state.personal_best_costs.size()) +
                    " values: must have one per particle (" + std::to_string(n) + ")");
  }
  for (double cost : state.personal_best_costs) {
    if (std::isnan(cost) || cost == -kInf) {
      return BadState("a personal best cost is NaN or -inf");
    }
  }
  if (state.best_position.empty() != (state.best_cost == kInf)) {
    return BadState("best_position must be empty exactly when best_cost is +inf");
  }
  if (!state.best_position.empty()) {
    if (state.best_position.size() != d) {
      return BadState("best_position has " + std::to_string(state.best_position.size()) +
                      " values: dimension must be " + std::to_string(d));
    }
    if (!std::isfinite(state.best_cost)) return BadState("best_cost is not finite");
  }
  if (state.iteration < 0 || state.last_improvement < 0 ||
      state.last_improvement > state.iteration) {
    return BadState("iteration " + std::to_string(state.iteration) + " / last improvement " +
                    std::to_string(state.last_improvement) + " are inconsistent");
  }
  if (state.history.size() != static_cast<std::size_t>(state.iteration)) {
    return BadState("history has " + std::to_string(state.history.size()) +
                    " records: must have one per iteration (" + std::to_string(state.iteration) +
                    ")");
  }

  Swarm swarm(std::move(bounds), std::move(options));
  if (swarm.options_.variant == Variant::kMatlab) {
    const int m = swarm.MinNeighborhoodSize();
    if (state.neighborhood_size < m || state.neighborhood_size > swarm.options_.swarm_size) {
      return BadState("neighborhood_size " + std::to_string(state.neighborhood_size) +
                      " must be in [" + std::to_string(m) + ", " +
                      std::to_string(swarm.options_.swarm_size) + "]");
    }
    if (!(state.adaptive_inertia >= swarm.options_.inertia_min &&
          state.adaptive_inertia <= swarm.options_.inertia_max)) {
      return BadState("adaptive inertia must be in [optimizer.inertia_min, optimizer.inertia_max]");
    }
    if (state.adaptive_counter < 0) return BadState("adaptive stall counter must be >= 0");
    swarm.inertia_ = state.adaptive_inertia;
    swarm.adaptive_counter_ = state.adaptive_counter;
    swarm.neighborhood_size_ = state.neighborhood_size;
  }
  if (!swarm.rng_.LoadState(state.rng_state)) return BadState("unreadable random-engine state");
  swarm.positions_ = state.positions;
  swarm.velocities_ = state.velocities;
  swarm.personal_best_positions_ = state.personal_best_positions;
  swarm.personal_best_costs_ = state.personal_best_costs;
  swarm.best_position_ = state.best_position;
  swarm.best_cost_ = state.best_cost;
  swarm.iteration_ = state.iteration;
  swarm.last_improvement_ = state.last_improvement;
  swarm.history_ = state.history;
  return swarm;
}

}  // namespace dptune::pso
