// Pareto archive and multi-objective PSO.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "coordinator/pso/pareto.hpp"

namespace dptune::pso {
namespace {

TEST(ParetoTest, Dominance) {
  EXPECT_TRUE(Dominates(std::vector<double>{1, 2}, std::vector<double>{1, 3}));
  EXPECT_FALSE(Dominates(std::vector<double>{1, 3}, std::vector<double>{1, 3}));
  EXPECT_FALSE(Dominates(std::vector<double>{0, 4}, std::vector<double>{1, 3}));
}

// After any sequence of inserts the archive holds only mutually non-dominated points, and every
// point ever refused or removed is dominated by (or equal to) a member.
TEST(ParetoTest, ArchiveHoldsOnlyNonDominatedPoints) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  ParetoArchive archive(1000);
  std::vector<std::vector<double>> all;
  for (int i = 0; i < 2000; ++i) {
    std::vector<double> f{u(rng), u(rng), u(rng)};
    all.push_back(f);
    archive.Insert({{}, f});
  }
  const auto& points = archive.points();
  ASSERT_FALSE(points.empty());
  for (const auto& a : points) {
    for (const auto& b : points) EXPECT_FALSE(Dominates(a.objectives, b.objectives));
  }
  for (const auto& f : all) {
    bool covered = false;
    for (const auto& p : points) {
      covered = covered || p.objectives == f || Dominates(p.objectives, f);
    }
    EXPECT_TRUE(covered);
  }
}

TEST(ParetoTest, CapacityDropsTheMostCrowdedAndKeepsExtremes) {
  ParetoArchive archive(3);
  // Points on the line f2 = 1 - f1: all non-dominated.
  for (double f1 : {0.0, 1.0, 0.5, 0.52}) archive.Insert({{}, {f1, 1 - f1}});
  ASSERT_EQ(archive.points().size(), 3u);
  bool has0 = false, has1 = false;
  for (const auto& p : archive.points()) {
    has0 = has0 || p.objectives[0] == 0.0;
    has1 = has1 || p.objectives[0] == 1.0;
  }
  EXPECT_TRUE(has0);
  EXPECT_TRUE(has1);
}

TEST(ParetoTest, NonFiniteObjectivesAreRefused) {
  ParetoArchive archive(10);
  EXPECT_FALSE(archive.Insert({{}, {std::nan(""), 1}}));
  EXPECT_FALSE(archive.Insert({{}, {INFINITY, 1}}));
  EXPECT_TRUE(archive.empty());
}

TEST(ParetoTest, PickByWeightsPicksTheEnds) {
  ParetoArchive archive(10);
  for (double f1 : {0.0, 0.25, 0.5, 1.0}) archive.Insert({{f1}, {f1, 1 - std::sqrt(f1)}});
  EXPECT_EQ(archive.PickByWeights(std::vector<double>{1, 0}).objectives[0], 0.0);
  EXPECT_EQ(archive.PickByWeights(std::vector<double>{0, 1}).objectives[0], 1.0);
}

// ZDT1 (Zitzler, Deb & Thiele 2000), n = 10: f1 = x1, g = 1 + 9 sum(x2..xn)/(n-1),
// f2 = g (1 - sqrt(f1/g)); the true front is g = 1, f2 = 1 - sqrt(f1), f1 in [0, 1].
std::vector<double> Zdt1(const std::vector<double>& x) {
  double sum = 0;
  for (size_t i = 1; i < x.size(); ++i) sum += x[i];
  const double g = 1 + 9 * sum / static_cast<double>(x.size() - 1);
  return {x[0], g * (1 - std::sqrt(x[0] / g))};
}

TEST(MopsoTest, ConvergesOnZdt1) {
  const int n = 10;
  Bounds bounds{std::vector<double>(n, 0.0), std::vector<double>(n, 1.0)};
  MopsoOptions options;
  options.swarm_size = 60;
  options.max_iterations = 250;
  auto swarm = MultiObjectiveSwarm::Create(bounds, options, 2);
  ASSERT_TRUE(swarm.ok()) << swarm.status().message();
  while (!swarm->Done()) {
    std::vector<std::vector<double>> f;
    for (const auto& x : swarm->Ask()) f.push_back(Zdt1(x));
    swarm->Tell(f);
  }
  const auto& front = swarm->archive().points();
  ASSERT_GE(front.size(), 30u);
  // Convergence: the mean vertical distance to the true front (generational distance in f2).
  // Random points have distance ~4; a converged MOPSO gets below 0.01; 0.05 is the bound.
  double gd = 0, f1_min = 1, f1_max = 0;
  for (const auto& p : front) {
    gd += p.objectives[1] - (1 - std::sqrt(p.objectives[0]));
    f1_min = std::min(f1_min, p.objectives[0]);
    f1_max = std::max(f1_max, p.objectives[0]);
  }
  gd /= static_cast<double>(front.size());
  EXPECT_LT(gd, 0.05);
  EXPECT_GE(gd, 0.0);
  // Spread: the front is covered end to end.
  EXPECT_LT(f1_min, 0.05);
  EXPECT_GT(f1_max, 0.95);
}

TEST(MopsoTest, SameSeedSameFront) {
  Bounds bounds{std::vector<double>(4, 0.0), std::vector<double>(4, 1.0)};
  MopsoOptions options;
  options.max_iterations = 30;
  auto run = [&] {
    auto swarm = MultiObjectiveSwarm::Create(bounds, options, 2);
    while (!swarm->Done()) {
      std::vector<std::vector<double>> f;
      for (const auto& x : swarm->Ask()) f.push_back(Zdt1(x));
      swarm->Tell(f);
    }
    std::vector<std::vector<double>> out;
    for (const auto& p : swarm->archive().points()) out.push_back(p.position);
    return out;
  };
  EXPECT_EQ(run(), run());
}

TEST(MopsoTest, InvalidOptions) {
  Bounds bounds{{0.0}, {1.0}};
  MopsoOptions options;
  EXPECT_NE(options.Validate(bounds, 1).message().find("optimizer.objectives = 1"), std::string::npos);
  options.archive_size = 0;
  EXPECT_NE(options.Validate(bounds, 2).message().find("optimizer.archive_size = 0: must be in [1, 65536]"),
            std::string::npos);
  // The size, weight and iteration rules are the single-objective swarm's, with its messages.
  options.archive_size = 100;
  options.c1 = -1e300;
  EXPECT_NE(options.Validate(bounds, 2).message().find("optimizer.c1 = -1e+300: must be in [0, 10]"),
            std::string::npos);
  options.c1 = 1.0;
  options.swarm_size = 1;
  EXPECT_NE(options.Validate(bounds, 2).message().find("optimizer.swarm_size = 1: must be in [2,"),
            std::string::npos);
}

}  // namespace
}  // namespace dptune::pso
