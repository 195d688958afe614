#include "coordinator/pso/swarm.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "tests/coordinator/pso/same_bits.hpp"
#include "tests/coordinator/pso/test_functions.hpp"

namespace dptune::pso {
namespace {

using Point = std::vector<double>;
using CostFn = std::function<double(const Point&)>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Sphere(const Point& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return s;
}

double Rastrigin(const Point& x) {
  double s = 10.0 * static_cast<double>(x.size());
  for (double v : x) s += v * v - 10.0 * std::cos(2.0 * std::numbers::pi * v);
  return s;
}

Bounds Box(int dimension, double lo, double hi) {
  return {Point(static_cast<std::size_t>(dimension), lo),
          Point(static_cast<std::size_t>(dimension), hi)};
}

Swarm MakeSwarm(const Bounds& bounds, const SwarmOptions& options) {
  auto swarm = Swarm::Create(bounds, options);
  EXPECT_TRUE(swarm.ok()) << swarm.status().message();
  return std::move(swarm).value();
}

// One Ask/Tell step with the cost computed here.
void Step(Swarm& swarm, const CostFn& cost) {
  const auto& xs = swarm.Ask();
  std::vector<double> costs(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) costs[i] = cost(xs[i]);
  swarm.Tell(costs);
}

// Runs until a stopping rule fires (elapsed time 0); optionally records every generation asked.
StopReason Minimize(Swarm& swarm, const CostFn& cost,
                    std::vector<std::vector<Point>>* asked = nullptr) {
  StopReason reason;
  while ((reason = swarm.CheckStop(0.0)) == StopReason::kNone) {
    if (asked != nullptr) asked->push_back(swarm.Ask());
    Step(swarm, cost);
  }
  return reason;
}

SwarmOptions NoStall(int iterations) {
  SwarmOptions options;
  options.max_iterations = iterations;
  options.function_tolerance = 0.0;
  options.max_stall_iterations = iterations;  // the window never fills: run all iterations
  return options;
}

// ---- Convergence ----

// With the defaults (stall rule: best changes by <= 1e-6 over 20 iterations) the swarm stops near
// the optimum; seeds 1-5 end with best 1e-9..3e-7, so 1e-5 leaves a 30x margin while still
// excluding any non-converged run (a random point of the box costs ~ d * 9).
TEST(SwarmConvergence, SphereDim2And10WithDefaultStopping) {
  for (Variant variant : {Variant::kGlobalBest, Variant::kMatlab}) {
    for (int d : {2, 10}) {
      SwarmOptions options;
      options.variant = variant;
      Swarm swarm = MakeSwarm(Box(d, -5.12, 5.12), options);
      const StopReason reason = Minimize(swarm, Sphere);
      EXPECT_EQ(reason, StopReason::kStall) << "d = " << d;
      EXPECT_LT(swarm.best_cost(), 1e-5) << "d = " << d;
      ASSERT_EQ(swarm.best_position().size(), static_cast<std::size_t>(d));
      for (double x : swarm.best_position()) EXPECT_NEAR(x, 0.0, std::sqrt(1e-5));
      EXPECT_DOUBLE_EQ(swarm.best_cost(), Sphere(swarm.best_position()));
    }
  }
}

// Without the stall rule, 500 iterations drive the 10-D sphere to ~1e-22 (gbest) / ~1e-32
// (kMatlab); 1e-15 is far above that and far below anything but real convergence.
TEST(SwarmConvergence, Sphere10FullBudgetIsPrecise) {
  for (Variant variant : {Variant::kGlobalBest, Variant::kMatlab}) {
    SwarmOptions options = NoStall(500);
    options.variant = variant;
    Swarm swarm = MakeSwarm(Box(10, -5.12, 5.12), options);
    EXPECT_EQ(Minimize(swarm, Sphere), StopReason::kMaxIterations);
    EXPECT_EQ(swarm.iteration(), 500);
    EXPECT_LT(swarm.best_cost(), 1e-15);
  }
}

// Rosenbrock's curved valley is slow for PSO; with 3000 iterations gbest reaches <= 1.2e-4 for
// d = 2..5 (seeds 1-5). Tolerance 1e-3 on the cost; at cost 1e-3 each coordinate is within a few
// 1e-2 of the optimum (1, ..., 1) along the valley, hence 0.05 on x.
TEST(SwarmConvergence, RosenbrockDim2To5GlobalBest) {
  for (int d = 2; d <= 5; ++d) {
    Swarm swarm = MakeSwarm(Box(d, -5.0, 5.0), NoStall(3000));
    Minimize(swarm, Rosenbrock);
    EXPECT_LT(swarm.best_cost(), 1e-3) << "d = " << d;
    for (double x : swarm.best_position()) EXPECT_NEAR(x, 1.0, 0.05) << "d = " << d;
  }
}

// kMatlab on Rosenbrock: seeds 1-5 end at <= 0.015 for d = 5 (its adaptive inertia explores more
// and refines less), <= 5e-5 for d <= 3. Tolerances: 0.05 on the cost, 0.15 on x for d = 4, 5;
// 1e-3 / 0.05 for d = 2, 3.
TEST(SwarmConvergence, RosenbrockDim2To5Matlab) {
  for (int d = 2; d <= 5; ++d) {
    SwarmOptions options = NoStall(3000);
    options.variant = Variant::kMatlab;
    Swarm swarm = MakeSwarm(Box(d, -5.0, 5.0), options);
    Minimize(swarm, Rosenbrock);
    const double cost_tol = d <= 3 ? 1e-3 : 0.05;
    const double x_tol = d <= 3 ? 0.05 : 0.15;
    EXPECT_LT(swarm.best_cost(), cost_tol) << "d = " << d;
    for (double x : swarm.best_position()) EXPECT_NEAR(x, 1.0, x_tol) << "d = " << d;
  }
}

// Rastrigin 2-D: the global minimum 0 at the origin; the nearest local minima cost ~0.995, so
// 1e-8 means the global basin was found and refined. Checked for five seeds (all reach 0 to
// double precision), not one hand-picked seed.
TEST(SwarmConvergence, Rastrigin2FindsGlobalMinimum) {
  for (Variant variant : {Variant::kGlobalBest, Variant::kMatlab}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SwarmOptions options = NoStall(500);
      options.variant = variant;
      options.seed = seed;
      Swarm swarm = MakeSwarm(Box(2, -5.12, 5.12), options);
      Minimize(swarm, Rastrigin);
      EXPECT_LT(swarm.best_cost(), 1e-8) << "seed " << seed;
      for (double x : swarm.best_position()) EXPECT_NEAR(x, 0.0, 1e-4) << "seed " << seed;
    }
  }
}

// ---- Bounds ----

// The optimum (10, -10, 3) lies outside the box in two coordinates, so particles hit the walls
// often. Every candidate must be inside; every coordinate sitting on a wall must have zero velocity
// (clamped, or standing still on it); the best is the projection (5, -5, 3).
TEST(SwarmBounds, CandidatesStayInsideAndClampedVelocitiesAreZero) {
  const Point centre = {10.0, -10.0, 3.0};
  const CostFn shifted = [&](const Point& x) {
    double s = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) s += (x[i] - centre[i]) * (x[i] - centre[i]);
    return s;
  };
  const Bounds bounds = Box(3, -5.0, 5.0);
  for (Variant variant : {Variant::kGlobalBest, Variant::kMatlab}) {
    SwarmOptions options = NoStall(200);
    options.variant = variant;
    Swarm swarm = MakeSwarm(bounds, options);
    int on_wall = 0;
    while (swarm.CheckStop(0.0) == StopReason::kNone) {
      for (const Point& x : swarm.Ask()) {
        for (int k = 0; k < 3; ++k) {
          ASSERT_GE(x[k], bounds.lower[k]);
          ASSERT_LE(x[k], bounds.upper[k]);
        }
      }
      Step(swarm, shifted);
      const SwarmState state = swarm.State();
      for (std::size_t i = 0; i < state.positions.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
          const double x = state.positions[i][k];
          if (x == bounds.lower[k] || x == bounds.upper[k]) {
            ++on_wall;
            ASSERT_EQ(state.velocities[i][k], 0.0) << "particle " << i << " dim " << k;
          }
        }
      }
    }
    EXPECT_GT(on_wall, 100);  // the test did exercise the clamp
    EXPECT_NEAR(swarm.best_position()[0], 5.0, 1e-9);
    EXPECT_NEAR(swarm.best_position()[1], -5.0, 1e-9);
    EXPECT_NEAR(swarm.best_position()[2], 3.0, 1e-6);
  }
}

TEST(SwarmInitialization, InitialPointsAndVelocities) {
  const Bounds bounds = {{0.0, -1.0}, {2.0, 1.0}};
  SwarmOptions options;
  options.swarm_size = 10;
  options.initial_points = {{0.0, 1.0}, {1.5, -0.5}};
  Swarm swarm = MakeSwarm(bounds, options);
  ASSERT_EQ(swarm.Ask().size(), 10u);
  EXPECT_EQ(swarm.Ask()[0], options.initial_points[0]);
  EXPECT_EQ(swarm.Ask()[1], options.initial_points[1]);
  EXPECT_NE(swarm.Ask()[2], swarm.Ask()[3]);
  bool nonzero = false;
  for (const Point& v : swarm.State().velocities) {
    for (int k = 0; k < 2; ++k) {
      const double span = bounds.upper[k] - bounds.lower[k];
      EXPECT_GE(v[k], -span);
      EXPECT_LT(v[k], span);
      nonzero = nonzero || v[k] != 0.0;
    }
  }
  EXPECT_TRUE(nonzero);

  options.initial_velocity = InitialVelocity::kZero;
  Swarm still = MakeSwarm(bounds, options);
  for (const Point& v : still.State().velocities) EXPECT_THAT(v, ::testing::Each(0.0));
}

// ---- Stopping rules ----

// Scripted costs: every particle of generation g gets script(g), so h[g] = min(script(0..g)).
void StepScripted(Swarm& swarm, double value) {
  swarm.Tell(std::vector<double>(swarm.Ask().size(), value));
}

// Returns the iteration at which CheckStop first returns `reason`, asserting kNone before.
int FirstStop(Swarm& swarm, const std::function<double(int)>& script, StopReason reason,
              int limit) {
  for (int g = 0; g < limit; ++g) {
    const StopReason now = swarm.CheckStop(0.0);
    if (now != StopReason::kNone) {
      EXPECT_EQ(now, reason);
      return swarm.iteration();
    }
    StepScripted(swarm, script(g));
  }
  return -1;
}

SwarmOptions StallOptions(int window) {
  SwarmOptions options;
  options.swarm_size = 4;
  options.max_iterations = 1000;
  options.max_stall_iterations = window;
  options.function_tolerance = 1e-6;
  return options;
}

// Best improves by 1 per generation up to generation 10 (best 90), then is flat. With S = 5 the
// rule compares h[k-5] with h[k-1]; they are both 90 first at k - 5 = 10, i.e. iteration 15.
TEST(SwarmStop, StallFiresExactlyAfterWindowOfFlatBest) {
  Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), StallOptions(5));
  const int at = FirstStop(
      swarm, [](int g) { return g <= 10 ? 100.0 - g : 90.0; }, StopReason::kStall, 100);
  EXPECT_EQ(at, 15);
  EXPECT_EQ(swarm.stall_iterations(), 4);  // last improvement at iteration 11 (generation 10)
}

// A flat best from the start stalls at the first iteration the rule is active: k = S + 2
// (MATLAB: its iteration count S + 1 exceeds S).
TEST(SwarmStop, StallNeedsMoreThanWindowIterationsAfterInitialSwarm) {
  Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), StallOptions(20));
  EXPECT_EQ(FirstStop(
                swarm, [](int) { return 3.0; }, StopReason::kStall, 100),
            22);
}

// |best| >= 1: relative change. Around 1e6, a drop of 0.2 per generation is 0.8 over the window
// (4 steps for S = 5): 8e-7 relative <= 1e-6, stall at k = 7. A drop of 0.3 gives 1.2e-6: never.
TEST(SwarmStop, StallIsRelativeForLargeCosts) {
  {
    Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), StallOptions(5));
    EXPECT_EQ(FirstStop(
                  swarm, [](int g) { return 1e6 - 0.2 * g; }, StopReason::kStall, 100),
              7);
  }
  {
    Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), StallOptions(5));
    EXPECT_EQ(FirstStop(
                  swarm, [](int g) { return 1e6 - 0.3 * g; }, StopReason::kStall, 100),
              -1);
  }
}

// |best| < 1: MATLAB divides by max(1, |best|), i.e. the change is absolute. At 0.5 a drop of
// 2e-7 per generation is 8e-7 over the window: stall (a truly relative 1.6e-6 would not).
TEST(SwarmStop, StallIsAbsoluteForSmallCosts) {
  Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), StallOptions(5));
  EXPECT_EQ(FirstStop(
                swarm, [](int g) { return 0.5 - 2e-7 * g; }, StopReason::kStall, 100),
            7);
}

TEST(SwarmStop, StallNeverFiresWithoutFiniteBest) {
  SwarmOptions options = StallOptions(2);
  options.max_iterations = 30;
  Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), options);
  EXPECT_EQ(FirstStop(
                swarm, [](int) { return kInf; }, StopReason::kMaxIterations, 100),
            30);
}

TEST(SwarmStop, MaxIterationsCountsEveryTell) {
  SwarmOptions options = NoStall(7);
  Swarm swarm = MakeSwarm(Box(2, -5.0, 5.0), options);
  EXPECT_EQ(swarm.CheckStop(0.0), StopReason::kNone);  // nothing evaluated yet
  EXPECT_EQ(Minimize(swarm, Sphere), StopReason::kMaxIterations);
  EXPECT_EQ(swarm.iteration(), 7);
  EXPECT_EQ(swarm.history().size(), 7u);
}

TEST(SwarmStop, TargetCostFiresAtFirstBestBelowIt) {
  SwarmOptions options = NoStall(500);
  options.target_cost = 1e-3;
  Swarm swarm = MakeSwarm(Box(3, -5.0, 5.0), options);
  EXPECT_EQ(Minimize(swarm, Sphere), StopReason::kTargetCost);
  EXPECT_LE(swarm.best_cost(), 1e-3);
  const auto& history = swarm.history();
  ASSERT_GE(history.size(), 2u);
  EXPECT_GT(history[history.size() - 2].best_cost, 1e-3);
}

TEST(SwarmStop, WallTimeAndOrder) {
  SwarmOptions options = NoStall(3);
  options.max_wall_time_s = 10.0;
  Swarm swarm = MakeSwarm(Box(2, -5.0, 5.0), options);
  Step(swarm, Sphere);
  EXPECT_EQ(swarm.CheckStop(10.0), StopReason::kNone);  // strictly more than the limit
  EXPECT_EQ(swarm.CheckStop(10.5), StopReason::kWallTime);
  Step(swarm, Sphere);
  Step(swarm, Sphere);
  EXPECT_EQ(swarm.CheckStop(10.5), StopReason::kMaxIterations);  // checked first

  SwarmOptions unlimited = NoStall(3);  // max_wall_time_s = 0: no limit
  Swarm other = MakeSwarm(Box(2, -5.0, 5.0), unlimited);
  Step(other, Sphere);
  EXPECT_EQ(other.CheckStop(1e12), StopReason::kNone);
}

TEST(SwarmStop, ToStringNames) {
  EXPECT_EQ(ToString(StopReason::kMaxIterations), "max_iterations");
  EXPECT_EQ(ToString(StopReason::kStall), "stall");
  EXPECT_EQ(ToString(StopReason::kWallTime), "wall_time");
  EXPECT_EQ(ToString(StopReason::kTargetCost), "target_cost");
  EXPECT_EQ(ToString(StopReason::kNone), "none");
}

// ---- Non-finite costs ----

TEST(SwarmNonFinite, AllNonFiniteMeansNoBestButTheSwarmMoves) {
  const Bounds bounds = Box(2, -1.0, 1.0);
  SwarmOptions options;
  options.swarm_size = 6;
  Swarm swarm = MakeSwarm(bounds, options);
  const std::vector<double> bad = {kNaN, kInf, -kInf, kNaN, kInf, -kInf};
  for (int it = 0; it < 3; ++it) {
    const std::vector<Point> before = swarm.Ask();
    swarm.Tell(bad);
    EXPECT_FALSE(swarm.has_best());
    EXPECT_TRUE(swarm.best_position().empty());
    EXPECT_EQ(swarm.best_cost(), kInf);
    EXPECT_NE(swarm.Ask(), before);  // inertia keeps the particles moving
  }
  EXPECT_EQ(swarm.history().back().best_cost, kInf);
  EXPECT_TRUE(std::isnan(swarm.history().back().mean_cost));
  EXPECT_THAT(swarm.State().personal_best_costs, ::testing::Each(kInf));
  EXPECT_EQ(swarm.stall_iterations(), 3);
}

TEST(SwarmNonFinite, HistoryMeanUsesFiniteCostsOnly) {
  SwarmOptions options;
  options.swarm_size = 5;
  Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), options);
  swarm.Tell(std::vector<double>{4.0, 2.0, kInf, kNaN, 3.0});
  EXPECT_EQ(swarm.best_cost(), 2.0);
  EXPECT_EQ(swarm.history()[0].best_cost, 2.0);
  EXPECT_EQ(swarm.history()[0].mean_cost, 3.0);
}

// Particles 0, 1, 2 always report -inf, NaN, +inf; the rest see the sphere. None of the bad
// values may become a best, and the others still converge (same 1e-5 as the sphere test; the
// swarm stops on stall).
TEST(SwarmNonFinite, SomeParticlesAlwaysBadStillConverges) {
  for (Variant variant : {Variant::kGlobalBest, Variant::kMatlab}) {
    SwarmOptions options;
    options.variant = variant;
    Swarm swarm = MakeSwarm(Box(4, -5.0, 5.0), options);
    while (swarm.CheckStop(0.0) == StopReason::kNone) {
      const auto& xs = swarm.Ask();
      std::vector<double> costs(xs.size());
      for (std::size_t i = 0; i < xs.size(); ++i) costs[i] = Sphere(xs[i]);
      costs[0] = -kInf;
      costs[1] = kNaN;
      costs[2] = kInf;
      swarm.Tell(costs);
      ASSERT_TRUE(std::isfinite(swarm.best_cost()));
      ASSERT_GE(swarm.best_cost(), 0.0);
    }
    EXPECT_LT(swarm.best_cost(), 1e-5);
    const SwarmState state = swarm.State();
    EXPECT_EQ(state.personal_best_costs[0], kInf);
    EXPECT_EQ(state.personal_best_costs[1], kInf);
    EXPECT_EQ(state.personal_best_costs[2], kInf);
  }
}

// ---- Bound handling ----

// Inertia alone (w = 1, c1 = c2 = 0): every particle flies straight at its initial velocity, so
// each handling's rule can be checked against its closed form. The box is [0, 1] in 2-D;
// velocities are drawn in [-1, 1), so particles hit walls within a few moves.
SwarmOptions Billiard(BoundHandling handling) {
  SwarmOptions options = NoStall(60);
  options.swarm_size = 8;
  options.inertia = 1.0;
  options.c1 = 0.0;
  options.c2 = 0.0;
  options.bound_handling = handling;
  return options;
}

// x folded into [0, 1] as a mirror hall does: the closed form of kReflect.
double Folded(double x) {
  double t = std::fmod(x, 2.0);
  if (t < 0.0) t += 2.0;
  return t <= 1.0 ? t : 2.0 - t;
}

TEST(SwarmBounds, ReflectIsAMirrorHall) {
  Swarm swarm = MakeSwarm(Box(2, 0.0, 1.0), Billiard(BoundHandling::kReflect));
  const SwarmState start = swarm.State();
  int reflected = 0;
  for (int t = 1; t <= 50; ++t) {
    StepScripted(swarm, 1.0);
    const SwarmState now = swarm.State();
    for (std::size_t i = 0; i < now.positions.size(); ++i) {
      for (int k = 0; k < 2; ++k) {
        const double x0 = start.positions[i][k];
        const double v0 = start.velocities[i][k];
        // 1e-12: t <= 50 moves of |v| < 1, each rounding by ~1e-16, and the folds.
        ASSERT_NEAR(now.positions[i][k], Folded(x0 + t * v0), 1e-12)
            << "particle " << i << " dim " << k << " move " << t;
        ASSERT_EQ(std::abs(now.velocities[i][k]), std::abs(v0));  // speed is kept exactly
        if (now.velocities[i][k] != v0) ++reflected;
      }
    }
  }
  EXPECT_GT(reflected, 100);  // the walls were hit
}

TEST(SwarmBounds, ClampStopsAtTheWallForGood) {
  Swarm swarm = MakeSwarm(Box(2, 0.0, 1.0), Billiard(BoundHandling::kClamp));
  // A coordinate that hits a wall is put on it with velocity 0 and stays there in every later
  // move: the trap issue 15 describes (nothing pulls it off again).
  std::vector<std::vector<double>> stuck_at(8, std::vector<double>(2, -1.0));  // -1: in flight
  for (int t = 0; t < 50; ++t) {
    StepScripted(swarm, 1.0);
    const SwarmState now = swarm.State();
    for (std::size_t i = 0; i < now.positions.size(); ++i) {
      for (int k = 0; k < 2; ++k) {
        const double x = now.positions[i][k];
        if (stuck_at[i][k] >= 0.0) {
          ASSERT_EQ(x, stuck_at[i][k]) << "particle " << i << " dim " << k << " left the wall";
          ASSERT_EQ(now.velocities[i][k], 0.0);
        } else if (x == 0.0 || x == 1.0) {
          ASSERT_EQ(now.velocities[i][k], 0.0);
          stuck_at[i][k] = x;
        }
      }
    }
  }
  int stuck = 0;
  for (const auto& particle : stuck_at) {
    for (double x : particle) stuck += x >= 0.0 ? 1 : 0;
  }
  // Of 16 coordinates; one still in flight after 50 moves needs |v0| < 1/50 (2 % each).
  EXPECT_GE(stuck, 14);
}

TEST(SwarmBounds, RandomBackTurnsTheVelocityInwards) {
  Swarm swarm = MakeSwarm(Box(2, 0.0, 1.0), Billiard(BoundHandling::kRandomBack));
  SwarmState before = swarm.State();
  int hits = 0;
  for (int t = 0; t < 50; ++t) {
    StepScripted(swarm, 1.0);
    const SwarmState now = swarm.State();
    for (std::size_t i = 0; i < now.positions.size(); ++i) {
      for (int k = 0; k < 2; ++k) {
        const double x = before.positions[i][k];
        const double v = before.velocities[i][k];
        if (x + v >= 0.0 && x + v <= 1.0) {
          ASSERT_EQ(now.positions[i][k], x + v);  // inside: plain flight
          ASSERT_EQ(now.velocities[i][k], v);
          continue;
        }
        ++hits;
        ASSERT_EQ(now.positions[i][k], x + v < 0.0 ? 0.0 : 1.0);  // onto the wall it crossed
        const double back = now.velocities[i][k];
        ASSERT_TRUE(back == 0.0 || std::signbit(back) != std::signbit(v)) << "turned around";
        ASSERT_LE(std::abs(back), std::abs(v));  // by a fraction u in [0, 1)
      }
    }
    before = now;
  }
  EXPECT_GT(hits, 50);
}

// ---- Topologies ----

// Five particles in 1-D, scripted costs {5, 4, 1, 3, 2}: particle 2 is the global best. With
// w = 0, c1 = 0 and c2 = 1 only the social term moves a particle, towards its neighbourhood's best. In a
// ring, particle 4's neighbourhood {3, 4, 0} is best at itself, so it stays; particle 0 follows
// particle 4 ({4, 0, 1}); particles 1 and 3 follow particle 2. Globally, particle 4 moves too.
TEST(SwarmTopology, RingFollowsTheNeighboursBest) {
  SwarmOptions options = NoStall(10);
  options.swarm_size = 5;
  options.inertia = 0.0;
  options.c1 = 0.0;
  options.c2 = 1.0;  // x + r2 (g - x), r2 in [0, 1): never past g
  options.initial_points = {{0.1}, {0.3}, {0.5}, {0.7}, {0.9}};
  const std::vector<double> costs = {5.0, 4.0, 1.0, 3.0, 2.0};
  auto moved = [&](Topology topology) {
    options.topology = topology;
    Swarm swarm = MakeSwarm(Box(1, 0.0, 1.0), options);
    swarm.Tell(costs);
    std::vector<double> x;
    for (const Point& p : swarm.Ask()) x.push_back(p[0]);
    return x;
  };
  const std::vector<double> ring = moved(Topology::kRing);
  EXPECT_EQ(ring[4], 0.9);  // its own neighbourhood's best
  EXPECT_EQ(ring[2], 0.5);  // the global best itself
  EXPECT_GT(ring[0], 0.1);  // towards particle 4 at 0.9 (r2 = 0 has probability 2^-53)
  EXPECT_LE(ring[0], 0.9);
  EXPECT_GT(ring[1], 0.3);  // towards particle 2 at 0.5
  EXPECT_LE(ring[1], 0.5);
  EXPECT_LT(ring[3], 0.7);  // towards particle 2 (cost 1 beats particle 4's 2)
  EXPECT_GE(ring[3], 0.5);
  const std::vector<double> global = moved(Topology::kGlobal);
  EXPECT_LT(global[4], 0.9);  // towards particle 2
  EXPECT_GE(global[4], 0.5);
  EXPECT_LE(global[0], 0.5);  // towards particle 2, never past it
}

TEST(SwarmTopology, NeighbourhoodSizes) {
  SwarmOptions options;
  options.swarm_size = 40;
  options.topology = Topology::kGlobal;
  EXPECT_EQ(MakeSwarm(Box(2, 0.0, 1.0), options).neighborhood_size(), 40);
  options.topology = Topology::kRing;
  EXPECT_EQ(MakeSwarm(Box(2, 0.0, 1.0), options).neighborhood_size(), 3);
  options.topology = Topology::kRandom;
  EXPECT_EQ(MakeSwarm(Box(2, 0.0, 1.0), options).neighborhood_size(), 10);  // floor(40 / 4)
}

// ---- Determinism ----

struct DeterminismCase {
  Variant variant;
  BoundHandling bounds;
  Topology topology;
};

TEST(SwarmDeterminism, SameSeedBitIdenticalDifferentSeedDiffers) {
  const DeterminismCase cases[] = {
      {Variant::kGlobalBest, BoundHandling::kClamp, Topology::kGlobal},
      {Variant::kMatlab, BoundHandling::kClamp, Topology::kGlobal},
      {Variant::kGlobalBest, BoundHandling::kReflect, Topology::kRing},
      {Variant::kGlobalBest, BoundHandling::kRandomBack, Topology::kRandom},
      {Variant::kMatlab, BoundHandling::kRandomBack, Topology::kGlobal},
  };
  for (const DeterminismCase& test : cases) {
    SCOPED_TRACE(static_cast<int>(test.bounds) * 10 + static_cast<int>(test.topology));
    SwarmOptions options = NoStall(100);
    options.variant = test.variant;
    options.bound_handling = test.bounds;
    options.topology = test.topology;
    options.seed = 42;
    std::vector<std::vector<Point>> asked_a, asked_b, asked_c;
    Swarm a = MakeSwarm(Box(3, -2.0, 2.0), options);
    Swarm b = MakeSwarm(Box(3, -2.0, 2.0), options);
    Minimize(a, Rosenbrock, &asked_a);
    Minimize(b, Rosenbrock, &asked_b);
    ASSERT_EQ(asked_a.size(), asked_b.size());
    for (std::size_t g = 0; g < asked_a.size(); ++g) {
      for (std::size_t i = 0; i < asked_a[g].size(); ++i) {
        ASSERT_TRUE(SameBits(asked_a[g][i], asked_b[g][i])) << "generation " << g;
      }
    }
    EXPECT_TRUE(SameBits(a.best_position(), b.best_position()));
    EXPECT_TRUE(SameBits({a.best_cost()}, {b.best_cost()}));

    options.seed = 43;
    Swarm c = MakeSwarm(Box(3, -2.0, 2.0), options);
    Minimize(c, Rosenbrock, &asked_c);
    EXPECT_FALSE(SameBits(asked_a[0][0], asked_c[0][0]));
    EXPECT_FALSE(SameBits(a.best_position(), c.best_position()));
  }
}

// ---- kMatlab adaptive parameters ----

// Flat costs after the initial swarm: the counter c grows by one per iteration. MATLAB's rule:
// N = min(N + m, 30) with m = max(2, floor(30 * 0.25)) = 7; W doubles while c < 2 (clamped at
// 1.1), halves once c > 5, never below 0.1. An improvement resets N to m.
TEST(SwarmMatlab, AdaptiveInertiaAndNeighborhood) {
  SwarmOptions options;
  options.variant = Variant::kMatlab;
  options.max_iterations = 100;
  Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), options);
  EXPECT_EQ(swarm.neighborhood_size(), 7);
  EXPECT_EQ(swarm.inertia(), 1.1);
  StepScripted(swarm, 5.0);  // initial swarm: no adaptation
  EXPECT_EQ(swarm.neighborhood_size(), 7);
  EXPECT_EQ(swarm.inertia(), 1.1);
  const int expected_n[] = {14, 21, 28, 30, 30, 30, 30, 30, 30};
  const double expected_w[] = {1.1, 1.1, 1.1, 1.1, 1.1, 0.55, 0.275, 0.1375, 0.1};
  for (int j = 0; j < 9; ++j) {
    StepScripted(swarm, 5.0);
    EXPECT_EQ(swarm.neighborhood_size(), expected_n[j]) << "iteration " << swarm.iteration();
    EXPECT_DOUBLE_EQ(swarm.inertia(), expected_w[j]) << "iteration " << swarm.iteration();
  }
  EXPECT_EQ(swarm.State().adaptive_counter, 9);
  StepScripted(swarm, 4.0);  // improvement: c = 8, N = m, W unchanged (c > 5 halves: clamped)
  EXPECT_EQ(swarm.neighborhood_size(), 7);
  EXPECT_EQ(swarm.State().adaptive_counter, 8);
  EXPECT_DOUBLE_EQ(swarm.inertia(), 0.1);
}

// ---- Exact pruning's repeat of a personal best ----

// A swarm clamped to the box piles up on the corner where the cost is least, and a particle
// there is asked its own personal best again: AtPersonalBest says so, and (the cost being a
// function of the position) such a candidate costs exactly its particle's best, which is what
// lets the run prune it (docs/pruning.md). Before the first finite cost nothing is at a best.
TEST(SwarmPruning, AParticleBackAtItsPersonalBestIsSeen) {
  SwarmOptions options = NoStall(40);
  options.swarm_size = 10;
  options.bound_handling = BoundHandling::kClamp;
  Swarm swarm = MakeSwarm(Box(2, 0.0, 1.0), options);
  const CostFn corner = [](const Point& x) { return 2.0 - x[0] - x[1]; };  // least at (1, 1)
  for (std::size_t i = 0; i < swarm.Ask().size(); ++i) EXPECT_FALSE(swarm.AtPersonalBest(i));
  int at_best = 0;
  for (int t = 0; t < 40; ++t) {
    Step(swarm, corner);
    const SwarmState state = swarm.State();
    for (std::size_t i = 0; i < swarm.Ask().size(); ++i) {
      const bool same = SameBits(swarm.Ask()[i], state.personal_best_positions[i]);
      EXPECT_EQ(swarm.AtPersonalBest(i), same) << "iteration " << t << " particle " << i;
      if (!swarm.AtPersonalBest(i)) continue;
      ++at_best;
      EXPECT_EQ(corner(swarm.Ask()[i]), swarm.personal_best_costs()[i]);
    }
  }
  EXPECT_GT(at_best, 100) << "of 400 candidates: the clamped swarm sits on the corner";
}

// Bits, not ==: -0.0 == 0.0, yet gains of either sign of zero need not give the same episode.
// And a best whose cost was never finite is no best.
TEST(SwarmPruning, AtPersonalBestComparesBitsAndNeedsAFiniteBest) {
  SwarmOptions options = NoStall(5);
  options.swarm_size = 2;
  const Bounds box = Box(1, -1.0, 1.0);
  SwarmState state = MakeSwarm(box, options).State();
  state.positions = {{0.0}, {-0.0}};
  state.personal_best_positions = {{0.0}, {0.0}};
  state.personal_best_costs = {3.0, 3.0};
  state.best_position = {0.0};
  state.best_cost = 3.0;
  state.iteration = 1;
  state.last_improvement = 1;
  state.history = {{3.0, 3.0}};
  auto restored = Swarm::Restore(box, options, state);
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  EXPECT_TRUE(restored->AtPersonalBest(0));
  EXPECT_FALSE(restored->AtPersonalBest(1));
  state.personal_best_costs = {kInf, 3.0};
  auto never = Swarm::Restore(box, options, state);
  ASSERT_TRUE(never.ok()) << never.status().message();
  EXPECT_FALSE(never->AtPersonalBest(0));
}

TEST(SwarmDeathTest, TellWithWrongNumberOfCostsAborts) {
  SwarmOptions options;
  options.swarm_size = 4;
  Swarm swarm = MakeSwarm(Box(2, -1.0, 1.0), options);
  EXPECT_DEATH(swarm.Tell(std::vector<double>(3, 1.0)), "check failed");
}

}  // namespace
}  // namespace dptune::pso
