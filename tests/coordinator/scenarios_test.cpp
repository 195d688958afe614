// Multi-scenario runs: case merging and validation, and the aggregate equals what the scenarios'
// own episodes give.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "config/config_proto.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/objectives.hpp"
#include "coordinator/tuning_run.hpp"
#include "worker/candidate.hpp"

namespace dptune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr char kTwoCases[] = R"(
scenario { name: "base" initial_q: [-10, -10, 4] t_final_s: 300 }
cases { name: "calm" }
cases { name: "pushed" weight: 3
        scenario { initial_q: [-5, 2, 1] }
        disturbance { phase { constant: [0.002, -0.001, 0.0005] } } }
search { name: "kq1" lower: 0.5 upper: 5 }
search { name: "kq2" lower: 0.5 upper: 5 }
optimizer { swarm_size: 6 max_iterations: 3 seed: 9 }
)";

pb::RunConfig Parse(const std::string& text) {
  auto config = ParseConfigText(text, "test.textproto");
  EXPECT_TRUE(config.ok()) << config.status().message();
  return config.ok() ? *config : pb::RunConfig();
}

TEST(ScenariosTest, CasesTakeTheRunsFieldsWhereEmpty) {
  auto scenarios = ToScenarios(Parse(kTwoCases), "test.textproto");
  ASSERT_TRUE(scenarios.ok()) << scenarios.status().message();
  ASSERT_EQ(scenarios->size(), 2u);
  const ScenarioSpec& calm = (*scenarios)[0];
  const ScenarioSpec& pushed = (*scenarios)[1];
  EXPECT_EQ(calm.name, "calm");
  EXPECT_EQ(calm.episode.scenario.initial_q, sim::Vec3(-10, -10, 4));
  EXPECT_TRUE(calm.episode.disturbance.empty());
  EXPECT_EQ(calm.weight, 1.0);
  EXPECT_EQ(pushed.episode.scenario.initial_q, sim::Vec3(-5, 2, 1));
  EXPECT_EQ(pushed.episode.scenario.t_final_s, 300.0);  // from the run's scenario
  ASSERT_EQ(pushed.episode.disturbance.phases.size(), 1u);
  EXPECT_EQ(pushed.episode.disturbance.phases[0].constant, sim::Vec3(0.002, -0.001, 0.0005));
  EXPECT_EQ(pushed.weight, 3.0);
}

TEST(ScenariosTest, WithoutCasesTheRunHasOneScenario) {
  auto scenarios = ToScenarios(PaperConfig(), "paper");
  ASSERT_TRUE(scenarios.ok());
  ASSERT_EQ(scenarios->size(), 1u);
  EXPECT_EQ((*scenarios)[0].name, "calm");
}

TEST(ScenariosTest, ValidationNamesTheCase) {
  auto bad = [](const std::string& text) {
    auto s = ToScenarios(Parse(text), "test.textproto");
    EXPECT_FALSE(s.ok()) << text;
    return s.ok() ? std::string() : s.status().message();
  };
  EXPECT_THAT(bad("cases { name: \"a\" } cases { name: \"a\" }"),
              HasSubstr("test.textproto: cases[1].name = \"a\": two cases have this name"));
  EXPECT_THAT(bad("cases { name: \"a,b\" }"), HasSubstr("must not contain commas"));
  EXPECT_THAT(bad("cases { name: \"a\" weight: -1 }"),
              HasSubstr("cases[0].weight = -1: must be finite and >= 0"));
  EXPECT_THAT(bad("cases { name: \"storm\" scenario { t_final_s: -3 } }"),
              HasSubstr("test.textproto: cases[0] (storm): scenario.t_final_s = -3: must be > 0"));
  EXPECT_THAT(bad("cost { aggregation: WEIGHTED_SUM } cases { name: \"a\" weight: 0 }"),
              HasSubstr("WEIGHTED_SUM needs a positive weight"));
}

struct Row {
  std::vector<double> gains;
  double cost = 0, calm = 0, pushed = 0;
  std::string status;
};

std::vector<Row> ReadRows(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "iteration,particle,kq1,kq2,cost,status,cached,worker,cost_calm,cost_pushed");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    Row r;
    r.gains = {std::stod(f[2]), std::stod(f[3])};
    r.cost = std::stod(f[4]);
    r.status = f[5];
    r.calm = std::stod(f[8]);
    r.pushed = std::stod(f[9]);
    rows.push_back(r);
  }
  return rows;
}

// Runs the tiny two-case config with `aggregation` and checks every row of evaluations.csv: the
// per-scenario columns are the scenarios' own episodes (recomputed here, bit for bit: the same
// pure function), and the cost is their aggregate. A pruned row (docs/pruning.md) holds lower
// bounds: each case's value at most the full episode's, and the cost their aggregate.
void CheckAggregation(const std::string& aggregation) {
  pb::RunConfig config = Parse(std::string(kTwoCases) + "cost { aggregation: " + aggregation + " }");
  auto setup = MakeRunSetup(config, "test", std::nullopt);
  ASSERT_TRUE(setup.ok()) << setup.status().message();
  const fs::path dir = fs::temp_directory_path() /
                       ("dptune-scenarios-" + aggregation + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  LocalEvaluator local(setup->ScenarioEpisodes(), setup->names, 2);
  TuningRunOptions options;
  options.output_dir = dir.string();
  options.final_metrics = false;
  auto result = RunTuning(*setup, local, options, nullptr);
  ASSERT_TRUE(result.ok()) << result.status().message();
  const std::vector<Row> rows = ReadRows((dir / "evaluations.csv").string());
  ASSERT_EQ(rows.size(), 18u);  // 3 iterations x 6 particles
  for (const Row& r : rows) {
    const double calm = EvaluateCandidate(setup->scenarios[0].episode, setup->names, r.gains).ise;
    const double pushed = EvaluateCandidate(setup->scenarios[1].episode, setup->names, r.gains).ise;
    EXPECT_NE(calm, pushed);
    if (r.status == "pruned") {
      EXPECT_LE(r.calm, calm);
      EXPECT_LE(r.pushed, pushed);
    } else {
      EXPECT_EQ(r.status, "ok");
      EXPECT_EQ(r.calm, calm);
      EXPECT_EQ(r.pushed, pushed);
    }
    double expected = 0;
    if (aggregation == "MEAN") expected = (r.calm + r.pushed) / 2;
    if (aggregation == "MAX") expected = std::max(r.calm, r.pushed);
    if (aggregation == "WEIGHTED_SUM") expected = 1 * r.calm + 3 * r.pushed;
    EXPECT_EQ(r.cost, expected) << aggregation;
  }
  fs::remove_all(dir);
}

TEST(ScenariosTest, MeanAggregatesPerScenarioCosts) { CheckAggregation("MEAN"); }
TEST(ScenariosTest, MaxAggregatesPerScenarioCosts) { CheckAggregation("MAX"); }
TEST(ScenariosTest, WeightedSumAggregatesPerScenarioCosts) { CheckAggregation("WEIGHTED_SUM"); }

// A failed scenario makes the candidate fail, whatever the others did.
TEST(ScenariosTest, AFailedScenarioIsAnInfiniteCost) {
  EXPECT_TRUE(std::isinf(Aggregate(Aggregation::kMean, std::vector<double>{1.0, INFINITY},
                                   std::vector<double>{1, 1})));
  EXPECT_TRUE(std::isinf(Aggregate(Aggregation::kWeightedSum, std::vector<double>{1.0, NAN},
                                   std::vector<double>{1, 0})));
}

}  // namespace
}  // namespace dptune
