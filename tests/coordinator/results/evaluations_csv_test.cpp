// evaluations.csv's layout (coordinator/results/evaluations_csv): the header of each kind of run,
// rows that read back bit for bit (failed and pruned candidates included), and rows that do not
// parse refused naming the column.

#include "coordinator/results/evaluations_csv.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dptune::results {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(EvaluationsCsvTest, HeadersOfEachKindOfRun) {
  EXPECT_EQ(EvaluationsCsv({"kq1", "kq2"}, {}, {}, false).Header(),
            "iteration,particle,kq1,kq2,cost,status,cached,worker");
  EXPECT_EQ(EvaluationsCsv({"kq1"}, {"calm", "sea4"}, {"ise", "effort"}, true).Header(),
            "iteration,particle,kq1,cost,status,cached,worker,cost_calm,cost_sea4,ise,effort,"
            "violation");
  EXPECT_EQ(EvaluationsCsv({"kq1"}, {"calm", "sea4"}, {"ise", "effort"}, true).columns(), 12u);
}

TEST(EvaluationsCsvTest, RowsReadBackBitForBit) {
  const EvaluationsCsv csv({"kq1", "kq2", "kq3"}, {"calm", "sea4"}, {"ise", "effort"}, true);
  // Values whose shortest text is long, a subnormal, a failed case (+inf), a pruned row.
  const std::vector<EvaluationRow> rows = {
      {7, 29, {0.1 + 0.2, 1e-310, 10.0}, 1003.2849468893545, sim::EpisodeStatus::kOk, false,
       "host-1", {1.0 / 3.0, 2.0 / 3.0}, {1003.2849468893545, 0.125}, 0.0},
      {8, 0, {1.0, 2.0, 3.0}, kInf, sim::EpisodeStatus::kDiverged, true, "", {kInf, 5.5},
       {kInf, kInf}, 2.5},
      {9, 3, {1.0, 2.0, 3.0}, 1500.25, sim::EpisodeStatus::kPruned, false, "w-2", {1500.25, 0.0},
       {1500.25, 1.0}, 0.0},
  };
  std::string text;
  for (const EvaluationRow& r : rows) csv.AppendRow(text, r.View());
  size_t start = 0;
  for (const EvaluationRow& want : rows) {
    const size_t end = text.find('\n', start);
    ASSERT_NE(end, std::string::npos);
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    auto got = csv.ParseRow(line);
    ASSERT_TRUE(got.ok()) << line << ": " << got.status().message();
    EXPECT_EQ(got->iteration, want.iteration);
    EXPECT_EQ(got->particle, want.particle);
    EXPECT_EQ(got->gains, want.gains) << line;  // == on doubles: bit for bit
    EXPECT_EQ(got->cost, want.cost);
    EXPECT_EQ(got->status, want.status);
    EXPECT_EQ(got->cached, want.cached);
    EXPECT_EQ(got->worker, want.worker);
    EXPECT_EQ(got->case_costs, want.case_costs);
    EXPECT_EQ(got->objectives, want.objectives);
    EXPECT_EQ(got->violation, want.violation);
    // Written again, the same text.
    std::string again;
    csv.AppendRow(again, got->View());
    EXPECT_EQ(again, line + "\n");
  }
  EXPECT_THAT(text, HasSubstr(",inf,diverged,1,,inf,5.5,inf,inf,2.5\n"));
}

TEST(EvaluationsCsvTest, RefusesRowsThatDoNotParseNamingTheColumn) {
  const EvaluationsCsv csv({"kq1"}, {"calm", "sea4"}, {}, false);
  const std::string good = "3,1,0.5,12,ok,0,w,6,18";
  ASSERT_TRUE(csv.ParseRow(good).ok());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"3,1,0.5,12,ok,0,w,6", "8 fields, the header has 9"},
      {"3,1,0.5,12,ok,0,w,6,18,7", "10 fields, the header has 9"},
      {"x,1,0.5,12,ok,0,w,6,18", "iteration = 'x': not a non-negative integer"},
      {"-3,1,0.5,12,ok,0,w,6,18", "iteration = '-3'"},
      {"3,1.5,0.5,12,ok,0,w,6,18", "particle = '1.5'"},
      {"3,1,0x1p3,12,ok,0,w,6,18", "kq1 = '0x1p3': not a number"},
      {"3,1,,12,ok,0,w,6,18", "kq1 = '': not a number"},
      {"3,1,0.5,12 ,ok,0,w,6,18", "cost = '12 ': not a number"},
      {"3,1,0.5,12,fine,0,w,6,18", "status = 'fine': not an episode status"},
      {"3,1,0.5,12,ok,yes,w,6,18", "cached = 'yes': not 0 or 1"},
      {"3,1,0.5,12,ok,0,w,6,eighteen", "cost_sea4 = 'eighteen': not a number"},
  };
  for (const auto& [line, message] : cases) {
    auto r = csv.ParseRow(line);
    ASSERT_FALSE(r.ok()) << line;
    EXPECT_THAT(r.status().message(), HasSubstr(message)) << line;
  }
}

}  // namespace
}  // namespace dptune::results
