// history.csv's layout (coordinator/results/history_csv): the columns of a one-swarm run, of
// islands and of a multi-objective run, and numbers as the shortest text that reads back.

#include "coordinator/results/history_csv.hpp"

#include <limits>

#include <gtest/gtest.h>

namespace dptune::results {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(HistoryCsvTest, OneSwarm) {
  const HistoryCsv csv(1, false);
  EXPECT_EQ(csv.Header(), "iteration,best_cost,mean_cost,evaluations,cache_hits,elapsed_s");
  std::string out;
  csv.AppendRow(out, {3, 0.1 + 0.2, kNaN, 90, 7, {}, 1.5, std::nullopt});
  EXPECT_EQ(out, "3,0.30000000000000004,nan,90,7,1.5\n");
}

TEST(HistoryCsvTest, IslandsHaveOneBestColumnEachBeforeElapsed) {
  const HistoryCsv csv(2, false);
  EXPECT_EQ(csv.Header(),
            "iteration,best_cost,mean_cost,evaluations,cache_hits,island0_best_cost,"
            "island1_best_cost,elapsed_s");
  std::string out;
  csv.AppendRow(out, {1, 5.0, 6.0, 60, 0, {5.0, kInf}, 0.25, std::nullopt});
  EXPECT_EQ(out, "1,5,6,60,0,5,inf,0.25\n");
}

TEST(HistoryCsvTest, AMultiObjectiveRunEndsWithTheFrontSize) {
  const HistoryCsv csv(1, true);
  EXPECT_EQ(csv.Header(),
            "iteration,best_cost,mean_cost,evaluations,cache_hits,elapsed_s,front_size");
  std::string out;
  csv.AppendRow(out, {2, 1e-300, 2.0, 40, 1, {}, 3.0, 12});
  EXPECT_EQ(out, "2,1e-300,2,40,1,3,12\n");
}

TEST(HistoryCsvDeathTest, ARowOfAnotherLayoutIsABug) {
  const HistoryCsv csv(2, false);
  std::string out;
  EXPECT_DEATH(csv.AppendRow(out, {1, 1.0, 1.0, 1, 0, {1.0}, 0.0, std::nullopt}), "");
}

}  // namespace
}  // namespace dptune::results
