// The in-process evaluator (coordinator/local_evaluator): one evaluation per job in the input
// order, each exactly what EvaluateCandidate gives for its scenario (so the thread count changes
// nothing), a job's cost bound honoured (pruned, with a cost at or above it), "local" as its
// worker, and its one-line description.

#include "coordinator/local_evaluator.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/config_text.hpp"

namespace dptune {
namespace {

// The paper's vessel and controller, shortened to 100 s so that a batch takes milliseconds; two
// scenarios that differ in the start.
sim::EpisodeSpec Scenario(const char* initial_q) {
  return testing::SpecFromText(std::string("scenario { t_final_s: 100 initial_q: ") + initial_q +
                                   " }\nsearch { name: \"kq1\" lower: 0.1 upper: 10 }\n"
                                   "search { name: \"kq2\" lower: 0.1 upper: 10 }\n",
                               "local.textproto");
}

std::vector<EvaluationJob> Jobs() {
  std::vector<EvaluationJob> jobs;
  for (int i = 0; i < 7; ++i) {
    jobs.push_back({{0.5 + i, 3.0 - 0.3 * i}, i % 2});
  }
  return jobs;
}

TEST(LocalEvaluatorTest, EachJobIsItsScenariosEpisodeInInputOrderWhateverTheThreads) {
  const std::vector<sim::EpisodeSpec> scenarios = {Scenario("[-10, -10, 4]"),
                                                   Scenario("[5, -2, 1]")};
  const std::vector<std::string> names = {"kq1", "kq2"};
  const std::vector<EvaluationJob> jobs = Jobs();
  for (int threads : {1, 2, 3}) {
    LocalEvaluator evaluator(scenarios, names, threads);
    auto got = evaluator.Evaluate(jobs);
    ASSERT_TRUE(got.ok()) << got.status().message();
    ASSERT_EQ(got->size(), jobs.size());
    for (size_t i = 0; i < jobs.size(); ++i) {
      const EpisodeOutcome want =
          EvaluateCandidate(scenarios[jobs[i].scenario], names, jobs[i].values);
      // Bit for bit: the same episode, whichever thread ran it.
      EXPECT_EQ((*got)[i].cost, want.cost) << "job " << i << ", " << threads << " threads";
      EXPECT_EQ((*got)[i].ise, want.ise) << i;
      EXPECT_EQ((*got)[i].effort, want.effort) << i;
      EXPECT_EQ((*got)[i].rhs_evaluations, want.rhs_evaluations) << i;
      EXPECT_EQ((*got)[i].status, sim::EpisodeStatus::kOk) << i;
      EXPECT_EQ((*got)[i].worker, "local");
      EXPECT_FALSE((*got)[i].cached);
    }
    // The two scenarios are different episodes (the test would not see a mixed-up index else).
    EXPECT_NE((*got)[0].cost, EvaluateCandidate(scenarios[1], names, jobs[0].values).cost);
  }
  EXPECT_TRUE(LocalEvaluator(scenarios, names, 2).Evaluate({}).value().empty());
}

TEST(LocalEvaluatorTest, AJobsCostBoundPrunesItsEpisode) {
  const sim::EpisodeSpec spec = Scenario("[-10, -10, 4]");
  const std::vector<std::string> names = {"kq1", "kq2"};
  LocalEvaluator evaluator(spec, names, 2);
  const EpisodeOutcome full = EvaluateCandidate(spec, names, std::vector<double>{2.0, 2.0});
  ASSERT_TRUE(std::isfinite(full.cost));
  std::vector<EvaluationJob> jobs = {{{2.0, 2.0}, 0, full.cost / 4},
                                     {{2.0, 2.0}, 0, 2 * full.cost}};
  auto got = evaluator.Evaluate(jobs);
  ASSERT_TRUE(got.ok());
  EXPECT_EQ((*got)[0].status, sim::EpisodeStatus::kPruned);
  EXPECT_GE((*got)[0].cost, full.cost / 4) << "a pruned cost is at or above its bound";
  EXPECT_LT((*got)[0].rhs_evaluations, full.rhs_evaluations) << "it stopped early";
  EXPECT_EQ((*got)[1].status, sim::EpisodeStatus::kOk) << "a bound above the cost changes nothing";
  EXPECT_EQ((*got)[1].cost, full.cost);
}

TEST(LocalEvaluatorTest, DescribesItsThreads) {
  const sim::EpisodeSpec spec = Scenario("[-10, -10, 4]");
  EXPECT_EQ(LocalEvaluator(spec, {"kq1", "kq2"}, 1).Describe(), "in-process, 1 thread");
  EXPECT_EQ(LocalEvaluator(spec, {"kq1", "kq2"}, 4).Describe(), "in-process, 4 threads");
}

}  // namespace
}  // namespace dptune
