// Exact pruning (issue 14, part 2): with `optimizer { prune: true }` (the default) an episode stops
// once its running cost shows that its candidate cannot beat its particle's personal best. The
// swarm's path must not change: every candidate position, the best of every iteration, best.json's
// gains and cost and the stop are the same bit for bit as with `prune: false`; rows that ran to
// the end have the same cost; a pruned row's cost is a lower bound of the full one. And it must
// save work (fewer right-hand-side evaluations), or it is not worth having.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "config/config_proto.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/tuning_run.hpp"
#include "tests/coordinator/stop_after.hpp"
#include "tests/support/temp_dir.hpp"

namespace dptune {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) { return testing::TempDir("prune", name); }

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    rows.push_back(std::move(fields));
  }
  return rows;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

RunSetup MakeSetup(const std::string& text, bool prune) {
  auto config = ParseConfigText(text, "test");
  EXPECT_TRUE(config.ok()) << config.status().message();
  config->mutable_optimizer()->set_prune(prune);
  auto setup = MakeRunSetup(*config, "test", std::nullopt);
  EXPECT_TRUE(setup.ok()) << setup.status().message();
  return *setup;
}

TuningResult RunIt(const RunSetup& setup, const std::string& dir, RunObserver* observer = nullptr,
                 bool resume = false, const std::atomic<bool>* stop = nullptr) {
  LocalEvaluator local(setup.ScenarioEpisodes(), setup.names, 2);
  TuningRunOptions options;
  options.run_id = "prune";
  options.output_dir = dir;
  options.resume = resume;
  options.stop_requested = stop;
  options.final_metrics = false;
  auto result = RunTuning(setup, local, options, observer);
  EXPECT_TRUE(result.ok()) << result.status().message();
  return result.ok() ? *result : TuningResult{};
}

// The swarm's path of two runs is the same: positions of every row, each iteration's best, the
// best gains and cost, the stop. Rows that ran to the end in both agree bit for bit; a row pruned
// in one costs at least that lower bound in the other. Returns the rows pruned in `pruned`.
int ExpectSamePath(const std::string& full, const std::string& pruned, size_t dimension) {
  const auto a = ReadCsv(full + "/evaluations.csv");
  const auto b = ReadCsv(pruned + "/evaluations.csv");
  EXPECT_EQ(a.size(), b.size());
  const size_t cost = 2 + dimension, status = cost + 1;
  int pruned_rows = 0;
  for (size_t r = 0; r < std::min(a.size(), b.size()); ++r) {
    bool same_candidate = true;
    for (size_t f = 0; f < cost; ++f) same_candidate = same_candidate && a[r][f] == b[r][f];
    EXPECT_TRUE(same_candidate) << "row " << r << ": another candidate";
    if (!same_candidate) break;
    const bool a_pruned = a[r][status] == "pruned", b_pruned = b[r][status] == "pruned";
    pruned_rows += b_pruned ? 1 : 0;
    if (!a_pruned && !b_pruned) {
      EXPECT_EQ(a[r][cost], b[r][cost]) << "row " << r;
      EXPECT_EQ(a[r][status], b[r][status]) << "row " << r;
    } else if (a_pruned != b_pruned) {
      const auto& complete = a_pruned ? b[r] : a[r];
      const auto& bound = a_pruned ? a[r] : b[r];
      EXPECT_GE(std::stod(complete[cost]), std::stod(bound[cost])) << "row " << r;
    }
    // In the data rows of several scenarios, each case's cost is also a lower bound or equal.
    if (!a_pruned && !b_pruned) {
      for (size_t f = status + 3; f < a[r].size() && f < b[r].size(); ++f) {
        EXPECT_EQ(a[r][f], b[r][f]) << "row " << r << " field " << f;
      }
    }
  }
  const auto ha = ReadCsv(full + "/history.csv");
  const auto hb = ReadCsv(pruned + "/history.csv");
  EXPECT_EQ(ha.size(), hb.size());
  for (size_t r = 0; r < std::min(ha.size(), hb.size()); ++r) {
    EXPECT_EQ(ha[r][1], hb[r][1]) << "best_cost of iteration " << r + 1;
    EXPECT_EQ(ha[r][3], hb[r][3]) << "evaluations of iteration " << r + 1;
  }
  const auto ja = ReadJson(full + "/best.json");
  const auto jb = ReadJson(pruned + "/best.json");
  EXPECT_EQ(ja["cost"], jb["cost"]);
  EXPECT_EQ(ja["gains"], jb["gains"]);
  EXPECT_EQ(ja["iterations"], jb["iterations"]);
  EXPECT_EQ(ja["stop_reason"], jb["stop_reason"]);
  EXPECT_EQ(ja["episodes_pruned"], 0);
  EXPECT_EQ(jb["episodes_pruned"].get<int>() > 0, pruned_rows > 0);
  return pruned_rows;
}

// The paper's problem, shortened (200 s episodes, 15 iterations) so that the table runs in
// seconds under the sanitizers; each optimiser variant that compares costs in its own way, and islands (migrants
// replace personal bests).
std::string PaperShort(const std::string& optimizer) {
  return R"(
scenario { t_final_s: 200 }
search { name: "kq1" lower: 0.001 upper: 10 }
search { name: "kq2" lower: 0.001 upper: 10 }
search { name: "kq3" lower: 0.001 upper: 10 }
optimizer { max_iterations: 15 seed: 4 )" + optimizer + " }";
}

// Runs `text` with and without pruning: the same path (ExpectSamePath), something pruned, and less
// work with pruning.
void ExpectPruningKeepsThePath(const std::string& text, size_t dimension) {
  const std::string full = TempDir("full"), pruned = TempDir("pruned");
  const TuningResult a = RunIt(MakeSetup(text, false), full);
  const TuningResult b = RunIt(MakeSetup(text, true), pruned);
  EXPECT_EQ(a.best_cost, b.best_cost);
  EXPECT_EQ(a.best_position, b.best_position);
  EXPECT_GT(ExpectSamePath(full, pruned, dimension), 0) << "nothing was pruned";
  EXPECT_LT(b.rhs_evaluations, a.rhs_evaluations);
  EXPECT_EQ(ReadJson(pruned + "/best.json")["rhs_evaluations"], b.rhs_evaluations);
  fs::remove_all(full);
  fs::remove_all(pruned);
}

// Each optimiser variant, with and without the cache, and each single objective (the bound is on
// the objective's own integral).
TEST(PruningTest, TheSwarmsPathIsTheSameForEveryVariantAndSavesWork) {
  const std::vector<std::string> variants = {
      PaperShort("swarm_size: 12 max_stall_iterations: 8 cache: false"),
      PaperShort("swarm_size: 12 variant: MATLAB cache: false"),
      PaperShort("swarm_size: 12 topology: RING cache: false"),
      PaperShort("swarm_size: 6 islands: 3 migration_interval: 3 cache: false"),
      PaperShort("swarm_size: 12 max_stall_iterations: 8 cache: true"),
      PaperShort("swarm_size: 12 cache: false") + " cost { objectives: [ITAE] }",
      PaperShort("swarm_size: 12 cache: false") + " cost { objectives: [EFFORT] }",
  };
  for (const std::string& text : variants) {
    SCOPED_TRACE(text.substr(text.find("optimizer")));
    ExpectPruningKeepsThePath(text, 3);
  }
}

// Several scenarios: each case's episode stops where the aggregate is sure to reach the bound,
// counting the cases before it (ScenarioBound), for each aggregation.
std::string TwoCases(bool cache) {
  return std::string(R"(
scenario { initial_q: [-10, -10, 4] t_final_s: 200 }
cases { name: "calm" }
cases { name: "pushed" weight: 3
        scenario { initial_q: [-5, 2, 1] }
        disturbance { phase { constant: [0.002, -0.001, 0.0005] } } }
search { name: "kq1" lower: 0.001 upper: 10 }
search { name: "kq2" lower: 0.001 upper: 10 }
optimizer { swarm_size: 10 max_iterations: 12 max_stall_iterations: 100 seed: 2 cache: )") +
         (cache ? "true" : "false") + " }\n";
}

TEST(PruningTest, SeveralScenariosKeepThePathForEachAggregation) {
  for (const bool cache : {true, false}) {
    for (const char* aggregation : {"MEAN", "MAX", "WEIGHTED_SUM"}) {
      SCOPED_TRACE(std::string(aggregation) + (cache ? ", cache on" : ", cache off"));
      ExpectPruningKeepsThePath(TwoCases(cache) + "cost { aggregation: " + aggregation + " }", 2);
    }
  }
}

// A candidate at its particle's personal-best position costs exactly that best (an episode is a
// function of its gains), so it cannot change the swarm: its bound is 0 and its episodes stop
// after their first step. A swarm clamped to the box's corner asks such repeats most of the time
// (with the cache on they are cache hits; off, this is what prunes them). Every row of the full
// run that repeats its particle's best so far (found from that run's own rows: the best is the
// least cost that ran to the end, a later equal cost not replacing it) is pruned in the pruned
// run, in every case.
TEST(PruningTest, ARepeatOfItsParticlesBestIsPrunedAtItsFirstStep) {
  for (const bool two_cases : {false, true}) {
    SCOPED_TRACE(two_cases ? "two cases" : "one case");
    const std::string text = two_cases ? TwoCases(false)
                                       : PaperShort("swarm_size: 12 max_stall_iterations: 100 "
                                                    "cache: false");
    const size_t dimension = two_cases ? 2 : 3;
    const std::string full = TempDir("repeat-full"), pruned = TempDir("repeat-pruned");
    const TuningResult a = RunIt(MakeSetup(text, false), full);
    const TuningResult b = RunIt(MakeSetup(text, true), pruned);
    ExpectSamePath(full, pruned, dimension);
    const auto rows = ReadCsv(full + "/evaluations.csv");
    const auto pruned_rows = ReadCsv(pruned + "/evaluations.csv");
    ASSERT_EQ(rows.size(), pruned_rows.size());
    const size_t cost = 2 + dimension, status = cost + 1;
    std::map<std::string, std::vector<std::string>> best;  // particle -> its best's position
    std::map<std::string, double> best_cost;
    int repeats = 0;
    for (size_t r = 0; r < rows.size(); ++r) {
      const std::string& particle = rows[r][1];
      const std::vector<std::string> position(rows[r].begin() + 2, rows[r].begin() + cost);
      if (best.count(particle) != 0 && best[particle] == position) {
        ++repeats;
        EXPECT_EQ(pruned_rows[r][status], "pruned") << "row " << r;
        EXPECT_EQ(std::stod(rows[r][cost]), best_cost[particle]) << "row " << r;
      }
      if (rows[r][status] != "ok") continue;
      const double c = std::stod(rows[r][cost]);
      if (best_cost.count(particle) == 0 || c < best_cost[particle]) {
        best_cost[particle] = c;
        best[particle] = position;
      }
    }
    EXPECT_GT(repeats, 0) << "of " << rows.size() << " rows: no repeat to test";
    EXPECT_GE(b.episodes_pruned, repeats * (two_cases ? 2 : 1));
    EXPECT_LT(b.rhs_evaluations, a.rhs_evaluations);
    fs::remove_all(full);
    fs::remove_all(pruned);
  }
}

// Constraints (issue 16): the swarm is told Deb's rules as one number (SwarmCost). Pruning stays
// exact: a candidate stopped at a feasible personal best's cost cannot beat it, feasible or not,
// and an infeasible personal best gives a bound no episode reaches. The paper's problem with
// thruster limits and a demand not to ask for more surge or sway force than they give.
constexpr char kConstrained[] = R"(
scenario { t_final_s: 200 }
thrusters { max_force: [0.5, 0.5, 0.1] }
constraint { kind: THRUSTER_USAGE axis: X max: 1 }
constraint { kind: THRUSTER_USAGE axis: Y max: 1 }
search { name: "kq1" lower: 0.001 upper: 10 }
search { name: "kq2" lower: 0.001 upper: 10 }
search { name: "kq3" lower: 0.001 upper: 10 }
optimizer { swarm_size: 12 max_iterations: 15 max_stall_iterations: 100 seed: 4 cache: false }
)";

TEST(PruningTest, AConstrainedRunKeepsThePathAndItsBestIsFeasible) {
  ExpectPruningKeepsThePath(kConstrained, 3);
  // The rows say each candidate's violation; the swarm met both kinds.
  const RunSetup setup = MakeSetup(kConstrained, true);
  const std::string dir = TempDir("constrained");
  LocalEvaluator local(setup.ScenarioEpisodes(), setup.names, 2);
  TuningRunOptions options;
  options.run_id = "constrained";
  options.output_dir = dir;
  auto result = RunTuning(setup, local, options, nullptr);
  ASSERT_TRUE(result.ok()) << result.status().message();
  std::ifstream in(dir + "/evaluations.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_TRUE(header.ends_with(",violation")) << header;
  int feasible = 0, infeasible = 0;
  for (const auto& row : ReadCsv(dir + "/evaluations.csv")) {
    if (row[6] != "ok") continue;
    (std::stod(row.back()) > 0 ? infeasible : feasible) += 1;
  }
  EXPECT_GT(feasible, 0);
  EXPECT_GT(infeasible, 0);
  // best.json: the best is feasible, says its measures, and its cost is its ISE.
  const nlohmann::json best = ReadJson(dir + "/best.json");
  EXPECT_EQ(best["cost"].get<double>(), result->best_cost);
  EXPECT_LT(result->best_cost, 1e6);
  const nlohmann::json& c = best["constraints"];
  EXPECT_EQ(c["feasible"], true);
  EXPECT_EQ(c["violation"], 0.0);
  ASSERT_EQ(c["cases"].size(), 1u);
  ASSERT_EQ(c["cases"][0]["measures"].size(), 2u);
  for (const auto& m : c["cases"][0]["measures"]) {
    EXPECT_EQ(m["kind"], "thruster_usage");
    EXPECT_LE(m["value"].get<double>(), 1.0);
    EXPECT_EQ(m["binds"], m["value"].get<double>() >= 0.99);
  }
  fs::remove_all(dir);
}

// A multi-objective run is not pruned (docs/pruning.md): its jobs carry no bound, and it is the
// same run with prune on or off.
TEST(PruningTest, AMultiObjectiveRunSimulatesEveryEpisodeWhole) {
  const std::string text =
      PaperShort("swarm_size: 8 cache: false") + " cost { objectives: [ISE, EFFORT] }";
  const std::string off = TempDir("mo-off"), on = TempDir("mo-on");
  const TuningResult a = RunIt(MakeSetup(text, false), off);
  const TuningResult b = RunIt(MakeSetup(text, true), on);
  EXPECT_EQ(b.episodes_pruned, 0);
  EXPECT_EQ(a.rhs_evaluations, b.rhs_evaluations);
  EXPECT_GT(b.rhs_evaluations, 0);
  std::ifstream ea(off + "/evaluations.csv"), eb(on + "/evaluations.csv");
  std::stringstream sa, sb;
  sa << ea.rdbuf();
  sb << eb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  EXPECT_EQ(sb.str().find("pruned"), std::string::npos);
  fs::remove_all(off);
  fs::remove_all(on);
}

// A pruned run stopped and resumed equals the same run done at once: the refilled cache holds
// pruned rows as "cost >= x" exactly as the live cache did, so even the cache hits and the rows'
// lower bounds agree (one scenario and two). Without the cache, the checkpoint's personal bests
// give the resumed run the same repeats to prune.
TEST(PruningTest, AStoppedAndResumedPrunedRunEqualsOneRun) {
  for (const std::string& text :
       {PaperShort("swarm_size: 12 max_stall_iterations: 100 cache: true"), TwoCases(true),
        PaperShort("swarm_size: 12 max_stall_iterations: 100 cache: false"), TwoCases(false)}) {
    const RunSetup setup = MakeSetup(text, true);
    const std::string whole = TempDir("whole"), parts = TempDir("parts");
    const TuningResult one = RunIt(setup, whole);
    std::atomic<bool> stop{false};
    testing::StopAfter stopper(5, stop);
    EXPECT_EQ(RunIt(setup, parts, &stopper, false, &stop).iterations, 5);
    stop = false;
    const TuningResult resumed = RunIt(setup, parts, nullptr, true, &stop);
    EXPECT_EQ(resumed.best_cost, one.best_cost);
    EXPECT_EQ(resumed.best_position, one.best_position);
    EXPECT_EQ(resumed.cache_hits, one.cache_hits);
    EXPECT_EQ(resumed.rhs_evaluations, one.rhs_evaluations);
    EXPECT_EQ(resumed.episodes_pruned, one.episodes_pruned);
    EXPECT_GT(one.episodes_pruned, 0);
    const auto a = ReadCsv(whole + "/evaluations.csv");
    const auto b = ReadCsv(parts + "/evaluations.csv");
    ASSERT_EQ(a.size(), b.size());
    for (size_t r = 0; r < a.size(); ++r) EXPECT_EQ(a[r], b[r]) << "row " << r;
    fs::remove_all(whole);
    fs::remove_all(parts);
  }
}

}  // namespace
}  // namespace dptune
