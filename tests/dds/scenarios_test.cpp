// Multi-scenario runs over DDS: each (candidate, scenario) is its own job, and the result equals
// the in-process run's, bit for bit.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/process.hpp"

namespace dptune::testing {
namespace {

namespace fs = std::filesystem;

constexpr char kConfig[] = R"(
scenario { name: "base" initial_q: [-10, -10, 4] t_final_s: 600 }
cases { name: "calm" }
cases { name: "pushed" scenario { initial_q: [-5, 2, 1] }
        disturbance { phase { constant: [0.002, -0.001, 0.0005] } } }
cases { name: "sea4" disturbance { phase { sea_state { code: 4 seed: 7 } } } }
cost { aggregation: MAX }
search { name: "kq1" lower: 0.5 upper: 10 }
search { name: "kq3" lower: 0.5 upper: 10 }
optimizer { swarm_size: 12 max_iterations: 6 seed: 4 }
)";

// evaluations.csv without the cached and worker columns (who ran what differs).
std::string Core(const std::string& path) {
  std::stringstream in(Slurp(path));
  std::string line, out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    for (size_t i = 0; i < f.size(); ++i) {
      if (i == 6 || i == 7) continue;  // iteration,particle,kq1,kq3,cost,status,[cached,worker],...
      out += f[i] + ",";
    }
    out += "\n";
  }
  return out;
}

// Runs dir/c.textproto in process (into dir/local) and on 2 DDS workers (dir/dds): both exit 0.
void RunInProcessAndOverDds(const std::string& dir) {
  const CliResult local =
      RunDptune("run --in-process -q -c " + dir + "/c.textproto -o " + dir + "/local");
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const CliResult dds = RunDptune("run -w 2 -q -c " + dir + "/c.textproto -o " + dir + "/dds");
  ASSERT_EQ(dds.exit_code, 0) << dds.err;
}

// The two runs' best.json (in process, over DDS), which must give the same best cost and gains.
std::pair<nlohmann::json, nlohmann::json> BestsOf(const std::string& dir) {
  auto a = nlohmann::json::parse(Slurp(dir + "/local/best.json"));
  auto b = nlohmann::json::parse(Slurp(dir + "/dds/best.json"));
  EXPECT_EQ(a["cost"], b["cost"]);
  EXPECT_EQ(a["gains"], b["gains"]);
  return {std::move(a), std::move(b)};
}

TEST(DdsScenariosTest, EachScenarioIsATaskAndTheResultMatchesInProcess) {
  const std::string dir = FreshDir("dds-scenarios");
  std::ofstream(dir + "/c.textproto") << kConfig;
  ASSERT_NO_FATAL_FAILURE(RunInProcessAndOverDds(dir));
  const auto [a, b] = BestsOf(dir);
  EXPECT_EQ(b["scenarios"].size(), 3u);
  EXPECT_EQ(Core(dir + "/local/evaluations.csv"), Core(dir + "/dds/evaluations.csv"));
  // Three jobs per candidate went out (cache misses only: the cache sits in front of DDS).
  const auto stats = nlohmann::json::parse(Slurp(dir + "/dds/dds_stats.json"));
  EXPECT_EQ(stats["results_accepted"].get<int64_t>(), b["simulated"].get<int64_t>());
  EXPECT_EQ(b["episodes"].get<int64_t>(), 3 * b["evaluations"].get<int64_t>());
  fs::remove_all(dir);
}

// Constraints (issue 16) over DDS: each job's violation travels in its Result, and the run is the
// in-process one bit for bit (the violation column included), its best's constraints too.
TEST(DdsScenariosTest, AConstrainedRunMatchesInProcess) {
  const std::string dir = FreshDir("dds-constraints");
  std::ofstream(dir + "/c.textproto") << kConfig << R"(
thrusters { max_force: [0.5, 0.5, 0.1] }
constraint { kind: THRUSTER_USAGE axis: X max: 1 }
constraint { kind: SETTLING_TIME axis: Y max: 200 }
)";
  ASSERT_NO_FATAL_FAILURE(RunInProcessAndOverDds(dir));
  const auto [a, b] = BestsOf(dir);
  EXPECT_EQ(a["constraints"], b["constraints"]);
  ASSERT_TRUE(b["constraints"].contains("feasible"));
  const std::string rows = Core(dir + "/dds/evaluations.csv");
  EXPECT_EQ(Core(dir + "/local/evaluations.csv"), rows);
  EXPECT_NE(rows.find(",violation"), std::string::npos);
  // Some candidate was infeasible: a non-zero violation came over DDS.
  std::stringstream lines(rows);
  std::string line;
  std::getline(lines, line);
  bool violated = false;
  while (std::getline(lines, line)) {
    const std::string last = line.substr(0, line.size() - 1);  // Core ends each row with ","
    const double v = std::stod(last.substr(last.rfind(',') + 1));
    violated = violated || v > 0;
  }
  EXPECT_TRUE(violated);
  fs::remove_all(dir);
}

// Exact pruning without the cache over DDS (docs/pruning.md): the cases go out one generation
// each with their bounds, a candidate back at its particle's personal best goes out with the bound
// 0 and stops at its first step (71 of this run's 120 rows, measured), and the run is the
// in-process one bit for bit, the pruned rows' lower bounds and the counts of work included.
TEST(DdsScenariosTest, APrunedRunWithoutTheCacheMatchesInProcess) {
  const std::string dir = FreshDir("dds-pruned");
  std::string config = kConfig;
  const std::string from = "optimizer { swarm_size: 12 max_iterations: 6 seed: 4 }";
  ASSERT_NE(config.find(from), std::string::npos);
  config.replace(config.find(from), from.size(),
                 "optimizer { swarm_size: 12 max_iterations: 10 seed: 4 cache: false }");
  std::ofstream(dir + "/c.textproto") << config;
  ASSERT_NO_FATAL_FAILURE(RunInProcessAndOverDds(dir));
  const auto [a, b] = BestsOf(dir);
  EXPECT_EQ(a["rhs_evaluations"], b["rhs_evaluations"]);
  EXPECT_EQ(a["episodes_pruned"], b["episodes_pruned"]);
  EXPECT_GT(b["episodes_pruned"].get<int64_t>(), 0);
  const std::string rows = Core(dir + "/dds/evaluations.csv");
  EXPECT_EQ(Core(dir + "/local/evaluations.csv"), rows);
  EXPECT_NE(rows.find(",pruned,"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dptune::testing
