// best.json's record (coordinator/results/best_record): what is written reads back the same, to
// the bit; an older or smaller file reads with its optional fields empty; a malformed one is
// refused naming the file and the field.

#include "coordinator/results/best_record.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dptune::results {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

BestRecord Full() {
  BestRecord r;
  r.run_id = "20261218-101010-abcd";
  r.cost = 1003.2849468893545;
  // Not in alphabetical order: the file's object sorts them.
  r.gains = {{"kq2", 0.1 + 0.2}, {"kq1", 10.0}, {"kq3", 1e-300}};
  r.iterations = 22;
  r.evaluations = 660;
  r.cache_hits = 3;
  r.episodes = 1980;
  r.simulated = 1977;
  r.rhs_evaluations = 26803722;
  r.episodes_pruned = 12;
  r.scenarios = {"calm", "sea3"};
  r.aggregation = "mean";
  r.objectives = {"ise", "effort"};
  r.stop_reason = "stall";
  r.at_bounds = {{"kq1", "upper"}};
  r.cases = {{"calm", 1.5}, {"sea3", kInf}};
  r.stop_criteria_changes = {{12, "optimizer.max_iterations", "12", "20"}};
  r.stop_detail = "interrupted";
  r.constraints = json{{"feasible", true}};
  r.seed = std::numeric_limits<uint64_t>::max();
  r.elapsed_s = 1.25;
  r.evaluator = "in-process, 2 threads";
  r.config_hash = "16453296598142946020";
  r.controller = "modified";
  r.state = "finished";
  r.pareto_size = 7;
  r.pick_weights = std::vector<double>{0.5, 0.5};
  return r;
}

TEST(BestRecordTest, RoundTripsEveryFieldExactly) {
  const BestRecord r = Full();
  // Through the text, as the file holds it.
  auto back = ParseBestRecord(json::parse(ToJson(r).dump(2)), "best.json");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->run_id, r.run_id);
  EXPECT_EQ(back->cost, r.cost);  // exact: nlohmann-json writes the shortest round-trip text
  ASSERT_EQ(back->gains.size(), 3u);
  // Read back in the file's (sorted) key order; Gain() finds each by name, bit for bit.
  EXPECT_EQ(back->gains[0].first, "kq1");
  for (const auto& [name, value] : r.gains) {
    ASSERT_TRUE(back->Gain(name).has_value()) << name;
    EXPECT_EQ(*back->Gain(name), value) << name;
  }
  EXPECT_FALSE(back->Gain("kp1").has_value());
  EXPECT_EQ(back->iterations, 22);
  EXPECT_EQ(back->evaluations, 660);
  EXPECT_EQ(back->cache_hits, 3);
  EXPECT_EQ(back->episodes, 1980);
  EXPECT_EQ(back->simulated, 1977);
  EXPECT_EQ(back->rhs_evaluations, 26803722);
  EXPECT_EQ(back->episodes_pruned, 12);
  EXPECT_EQ(back->scenarios, r.scenarios);
  EXPECT_EQ(back->aggregation, "mean");
  EXPECT_EQ(back->objectives, r.objectives);
  EXPECT_EQ(back->stop_reason, "stall");
  EXPECT_EQ(back->at_bounds, r.at_bounds);
  ASSERT_EQ(back->cases.size(), 2u);
  EXPECT_EQ(back->cases[0].cost, 1.5);
  EXPECT_EQ(back->cases[1].cost, kInf) << "a failed case is null in the file and +inf again";
  ASSERT_EQ(back->stop_criteria_changes.size(), 1u);
  EXPECT_EQ(back->stop_criteria_changes[0].iteration, 12);
  EXPECT_EQ(back->stop_criteria_changes[0].to, "20");
  EXPECT_EQ(back->stop_detail, "interrupted");
  EXPECT_EQ(back->constraints, r.constraints);
  EXPECT_EQ(back->seed, r.seed) << "a seed above 2^63 stays exact";
  EXPECT_EQ(back->elapsed_s, 1.25);
  EXPECT_EQ(back->evaluator, r.evaluator);
  EXPECT_EQ(back->config_hash, r.config_hash);
  EXPECT_EQ(back->controller, "modified");
  EXPECT_EQ(back->state, "finished");
  EXPECT_EQ(back->pareto_size, 7);
  EXPECT_EQ(back->pick_weights, r.pick_weights);
  // And the text is a fixed point: writing what was read gives the same bytes.
  EXPECT_EQ(ToJson(*back).dump(2), ToJson(r).dump(2));
}

TEST(BestRecordTest, NoBestYetIsANullCostAndOptionalFieldsStayOut) {
  BestRecord r;
  r.run_id = "r";
  r.cost = kInf;
  r.state = "running";
  const json j = ToJson(r);
  EXPECT_TRUE(j["cost"].is_null());
  EXPECT_TRUE(j["gains"].is_object() && j["gains"].empty());
  for (const char* absent : {"cases", "stop_detail", "constraints", "pareto_size", "pick_weights"}) {
    EXPECT_FALSE(j.contains(absent)) << absent;
  }
  auto back = ParseBestRecord(j, "best.json");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->cost, kInf);
  EXPECT_FALSE(back->constraints.has_value());
  EXPECT_FALSE(back->pareto_size.has_value());
}

TEST(BestRecordTest, AnOlderFileWithTheCoreFieldsOnlyReads) {
  const json old = json::parse(R"({"run_id": "old", "cost": 12.5, "gains": {"kq1": 2},
                                   "iterations": 3, "evaluations": 90})");
  auto r = ParseBestRecord(old, "old/best.json");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->Gain("kq1"), 2.0);
  EXPECT_EQ(r->episodes_pruned, 0);
  EXPECT_TRUE(r->stop_criteria_changes.empty());
  EXPECT_TRUE(r->state.empty());
}

TEST(BestRecordTest, RefusesMalformedFilesNamingTheField) {
  const json good = ToJson(Full());
  struct Case {
    const char* what;
    json patch;  // a JSON merge patch applied to the good file
    const char* message;
  };
  const std::vector<Case> cases = {
      {"no run id", json::parse(R"({"run_id": null})"), "best.json: run_id: missing"},
      {"cost text", json::parse(R"({"cost": "low"})"), "best.json: cost: not a number or null"},
      {"gains list", json::parse(R"({"gains": [1, 2]})"), "best.json: gains: not an object"},
      {"gain text", json::parse(R"({"gains": {"kq1": "ten"}})"), "best.json: gains.kq1: not a number"},
      {"negative", json::parse(R"({"iterations": -1})"), "iterations: not a non-negative integer"},
      {"fraction", json::parse(R"({"evaluations": 1.5})"), "evaluations: not a non-negative integer"},
      {"too big", json::parse(R"({"iterations": 1e30})"), "iterations: not a non-negative integer"},
      {"bound side", json::parse(R"({"at_bounds": {"kq1": "middle"}})"),
       "at_bounds.kq1: not \"lower\" or \"upper\""},
      {"case cost", json::parse(R"({"cases": [{"name": "calm", "cost": "x"}]})"),
       "best.json: cases[0].cost: not a number or null"},
      {"case name", json::parse(R"({"cases": [{"cost": 1}]})"), "cases[0].name: missing"},
      {"change", json::parse(R"({"stop_criteria_changes": [{"iteration": 1, "field": "f", "from": 2, "to": "3"}]})"),
       "stop_criteria_changes[0].from: not a string"},
      {"scenarios", json::parse(R"({"scenarios": "calm"})"), "scenarios: not an array"},
      {"weights", json::parse(R"({"pick_weights": [0.5, "x"]})"), "pick_weights: holds a non-number"},
      {"seed", json::parse(R"({"seed": -3})"), "seed: not a non-negative integer"},
      {"state", json::parse(R"({"state": 1})"), "state: not a string"},
  };
  for (const Case& c : cases) {
    json bad = good;
    bad.merge_patch(c.patch);
    auto r = ParseBestRecord(bad, "best.json");
    ASSERT_FALSE(r.ok()) << c.what;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << c.what;
    EXPECT_THAT(r.status().message(), HasSubstr(c.message)) << c.what;
  }
  EXPECT_FALSE(ParseBestRecord(json::array(), "best.json").ok());
}

TEST(BestRecordTest, FilesWriteAtomicallyAndReadBackOrSayWhyNot) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("best-record-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "best.json").string();
  ASSERT_TRUE(WriteBestRecord(path, Full()).ok());
  auto back = ReadBestRecord(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(ToJson(*back), ToJson(Full()));

  auto missing = ReadBestRecord((dir / "none" / "best.json").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr("cannot read (is " + (dir / "none").string() +
                                                    " a results directory?)"));
  std::ofstream(path) << "{\"run_id\": ";
  auto torn = ReadBestRecord(path);
  ASSERT_FALSE(torn.ok());
  EXPECT_THAT(torn.status().message(), HasSubstr(path + ": not JSON"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dptune::results
