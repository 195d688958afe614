#include "coordinator/pso/islands.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/coordinator/pso/same_bits.hpp"
#include "tests/coordinator/pso/test_functions.hpp"

namespace dptune::pso {
namespace {

using Point = std::vector<double>;
using ::testing::HasSubstr;

Bounds Box(int d) {
  return {Point(static_cast<std::size_t>(d), -2.0), Point(static_cast<std::size_t>(d), 2.0)};
}

SwarmOptions Options() {
  SwarmOptions options;
  options.swarm_size = 6;
  options.max_iterations = 40;
  options.seed = 7;
  return options;
}

std::vector<double> Costs(const std::vector<Point>& xs) {
  std::vector<double> costs;
  for (const Point& x : xs) costs.push_back(Rosenbrock(x));
  return costs;
}

Islands Make(int k, int m, const SwarmOptions& options = Options()) {
  auto islands = Islands::Create(Box(3), options, {k, m});
  EXPECT_TRUE(islands.ok()) << islands.status().message();
  return std::move(islands).value();
}

// K = 1 is a plain Swarm: same candidates, bests and history, bit for bit.
TEST(Islands, OneIslandIsTheSwarm) {
  Islands one = Make(1, 5);
  auto swarm = Swarm::Create(Box(3), Options());
  ASSERT_TRUE(swarm.ok());
  while (swarm->CheckStop(0.0) == StopReason::kNone) {
    ASSERT_EQ(one.CheckStop(0.0), StopReason::kNone);
    ASSERT_EQ(one.Ask().size(), swarm->Ask().size());
    for (std::size_t i = 0; i < one.Ask().size(); ++i) {
      ASSERT_TRUE(SameBits(one.Ask()[i], swarm->Ask()[i])) << "iteration " << swarm->iteration();
    }
    const std::vector<double> costs = Costs(swarm->Ask());
    swarm->Tell(costs);
    one.Tell(costs);
  }
  EXPECT_EQ(one.CheckStop(0.0), swarm->CheckStop(0.0));
  EXPECT_TRUE(SameBits(one.best_position(), swarm->best_position()));
  ASSERT_EQ(one.history().size(), swarm->history().size());
  for (std::size_t g = 0; g < one.history().size(); ++g) {
    EXPECT_TRUE(SameBits(one.history()[g].best_cost, swarm->history()[g].best_cost));
    EXPECT_TRUE(SameBits(one.history()[g].mean_cost, swarm->history()[g].mean_cost));
  }
}

// Island 0 uses the run's seed, island j IslandSeed(seed, j); until the first migration each is
// exactly the swarm of its seed, and the batch is island 0's candidates, then island 1's, ...
TEST(Islands, IslandsAreSeededSwarmsUntilTheyMigrate) {
  const int m = 4;
  Islands three = Make(3, m);
  std::vector<Swarm> alone;
  for (int j = 0; j < 3; ++j) {
    SwarmOptions options = Options();
    if (j > 0) options.seed = IslandSeed(options.seed, j);
    alone.push_back(*Swarm::Create(Box(3), options));
  }
  EXPECT_NE(IslandSeed(7, 1), IslandSeed(7, 2));
  for (int g = 0; g < m; ++g) {
    ASSERT_EQ(three.Ask().size(), 18u);
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 6; ++i) {
        ASSERT_TRUE(SameBits(three.Ask()[static_cast<std::size_t>(6 * j + i)],
                             alone[static_cast<std::size_t>(j)].Ask()[static_cast<std::size_t>(i)]));
      }
    }
    three.Tell(Costs(three.Ask()));
    for (Swarm& s : alone) s.Tell(Costs(s.Ask()));
  }
  // Iteration m migrated: each island got its ring neighbour's best.
  double best = alone[0].best_cost();
  for (const Swarm& s : alone) best = std::min(best, s.best_cost());
  EXPECT_EQ(three.best_cost(), best);
  for (int j = 0; j < 3; ++j) {
    const double own = alone[static_cast<std::size_t>(j)].best_cost();
    const double neighbour = alone[static_cast<std::size_t>((j + 2) % 3)].best_cost();
    EXPECT_EQ(three.island(j).best_cost(), std::min(own, neighbour)) << "island " << j;
  }
  // The combined history is the best over islands and the mean of their means.
  const IterationRecord& last = three.history().back();
  EXPECT_EQ(last.best_cost, best);
  double mean = 0.0;
  for (const Swarm& s : alone) mean += s.history().back().mean_cost;
  EXPECT_DOUBLE_EQ(last.mean_cost, mean / 3.0);
}

// Scripted costs make island 1 the best by far; after one migration round island 2 holds it as
// its global best and its worst particle's personal best, and islands advance in lock-step.
TEST(Islands, MigrationMovesTheBestAlongTheRing) {
  Islands three = Make(3, 1);
  std::vector<double> costs(18, 100.0);
  costs[6 + 2] = 1.0;  // island 1, particle 2
  const Point winner = three.Ask()[6 + 2];
  three.Tell(costs);
  EXPECT_EQ(three.island(1).best_cost(), 1.0);
  EXPECT_EQ(three.island(2).best_cost(), 1.0);    // received from island 1
  EXPECT_EQ(three.island(0).best_cost(), 100.0);  // island 2's own best was sent, not island 1's
  EXPECT_TRUE(SameBits(three.island(2).best_position(), winner));
  const SwarmState two = three.island(2).State();
  EXPECT_EQ(two.personal_best_costs[0], 1.0);  // all were 100: the lowest index is replaced
  EXPECT_TRUE(SameBits(two.personal_best_positions[0], winner));
  three.Tell(std::vector<double>(18, 100.0));
  EXPECT_EQ(three.island(0).best_cost(), 1.0);  // one more hop
  for (int j = 0; j < 3; ++j) EXPECT_EQ(three.island(j).iteration(), 2);
  EXPECT_EQ(three.iteration(), 2);
}

// Stopping and restoring mid-run (from every island's State()) continues bit for bit.
TEST(Islands, RestoreContinuesBitForBit) {
  Islands whole = Make(4, 3);
  Islands first = Make(4, 3);
  for (int g = 0; g < 10; ++g) {
    whole.Tell(Costs(whole.Ask()));
    first.Tell(Costs(first.Ask()));
  }
  std::vector<SwarmState> states;
  for (int j = 0; j < first.count(); ++j) states.push_back(first.island(j).State());
  auto resumed = Islands::Restore(Box(3), Options(), {4, 3}, states);
  ASSERT_TRUE(resumed.ok()) << resumed.status().message();
  ASSERT_EQ(resumed->history().size(), whole.history().size());
  while (whole.CheckStop(0.0) == StopReason::kNone) {
    ASSERT_EQ(resumed->CheckStop(0.0), StopReason::kNone);
    for (std::size_t i = 0; i < whole.Ask().size(); ++i) {
      ASSERT_TRUE(SameBits(whole.Ask()[i], resumed->Ask()[i]));
    }
    whole.Tell(Costs(whole.Ask()));
    resumed->Tell(Costs(resumed->Ask()));
  }
  EXPECT_EQ(resumed->CheckStop(0.0), whole.CheckStop(0.0));
  EXPECT_TRUE(SameBits(resumed->best_position(), whole.best_position()));

  // A state per island is required, and they must be at one iteration.
  EXPECT_THAT(Islands::Restore(Box(3), Options(), {3, 3}, states).status().message(),
              HasSubstr("4 island state(s): optimizer.islands = 3"));
  states[2] = Make(4, 3).island(2).State();
  EXPECT_THAT(Islands::Restore(Box(3), Options(), {4, 3}, states).status().message(),
              HasSubstr("island 2 is at iteration 0, island 0 at 10"));
}

TEST(Islands, OptionsAreChecked) {
  auto refusal = [](int k, int m, int swarm_size) {
    SwarmOptions options = Options();
    options.swarm_size = swarm_size;
    auto islands = Islands::Create(Box(2), options, {k, m});
    return islands.ok() ? std::string() : islands.status().message();
  };
  EXPECT_THAT(refusal(0, 5, 6), HasSubstr("optimizer.islands = 0: must be in [1, 4096]"));
  EXPECT_THAT(refusal(5000, 5, 6), HasSubstr("optimizer.islands = 5000"));
  EXPECT_THAT(refusal(2, 0, 6), HasSubstr("optimizer.migration_interval = 0: must be >= 1"));
  EXPECT_THAT(refusal(4096, 5, 1000), HasSubstr("particles: must be at most 1048576"));
  EXPECT_EQ(refusal(2, 5, 6), "");
}

}  // namespace
}  // namespace dptune::pso
