// `dptune simulate` as a user runs it.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/sanitized.hpp"

namespace dptune::testing {
namespace {

using ::testing::HasSubstr;

TEST(SimulateCliTest, JsonHasTheDocumentedFields) {
  const CliResult r = RunDptune("simulate --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  for (const char* key : {"ise", "iae", "itae", "effort", "steps", "rhs_evaluations"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* axis : {"q1", "q2", "q3"}) {
    for (const char* key :
         {"rise_time_s", "settling_time_s", "overshoot_pct", "undershoot_pct", "final_value"}) {
      EXPECT_TRUE(j["axes"][axis].contains(key)) << axis << "." << key;
    }
  }
  EXPECT_GT(j["ise"].get<double>(), 0.0);
}

TEST(SimulateCliTest, GainsAndControllerOverridesChangeTheResult) {
  const auto base = nlohmann::json::parse(RunDptune("simulate --json").out);
  const CliResult tuned = RunDptune("simulate --json --gains kq1=10,kq2=10,kq3=4.125");
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  const auto t = nlohmann::json::parse(tuned.out);
  EXPECT_LT(t["ise"].get<double>(), base["ise"].get<double>());
  EXPECT_EQ(t["gains"]["kq3"], 4.125);
  const auto original = nlohmann::json::parse(RunDptune("simulate --json --controller original").out);
  EXPECT_EQ(original["controller"], "original");
  EXPECT_THAT(original["controller_note"].get<std::string>(), HasSubstr("reconstruction"));
}

TEST(SimulateCliTest, OutputDirectoryHoldsTrajectoryAndMetrics) {
  const std::string dir = FreshDir("simulate-out");
  const CliResult r = RunDptune("simulate -o " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream csv(dir + "/trajectory.csv");
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  EXPECT_EQ(header, "t,q1,q2,q3,p1,p2,p3,tau1,tau2,tau3,z3_1,z3_2,z3_3,b1,b2,b3");
  EXPECT_THAT(first, ::testing::StartsWith("0.00,-10,-10,4,0,0,0,"));
  int rows = 1;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 7501);  // the default 0.2 s grid over 1500 s (issue 13, item 12)
  EXPECT_LT(std::filesystem::file_size(dir + "/trajectory.csv"), 2'000'000u);
  std::ifstream metrics(dir + "/metrics.json");
  const auto j = nlohmann::json::parse(metrics);
  EXPECT_EQ(j["status"], "ok");
  // Every column of the header has its unit in metrics.json (issue 13, item 12).
  std::stringstream columns(header);
  for (std::string column; std::getline(columns, column, ',');) {
    EXPECT_TRUE(j["trajectory_units"].contains(column)) << column;
  }
  EXPECT_EQ(j["trajectory_units"]["q3"], "rad");
  EXPECT_EQ(j["trajectory_units"]["tau3"], "m*g*L");
  // --sample-dt sets the grid; the metrics do not depend on it (they use the recorded 0.01 s).
  const CliResult coarse = RunDptune("simulate --sample-dt 1 -o " + dir);
  ASSERT_EQ(coarse.exit_code, 0) << coarse.err;
  std::ifstream coarse_csv(dir + "/trajectory.csv");
  int coarse_rows = 0;
  for (std::string line; std::getline(coarse_csv, line);) ++coarse_rows;
  EXPECT_EQ(coarse_rows, 1 + 1501);
  std::ifstream coarse_metrics(dir + "/metrics.json");
  EXPECT_EQ(nlohmann::json::parse(coarse_metrics)["axes"], j["axes"]);
  EXPECT_EQ(RunDptune("simulate --sample-dt 0 -o " + dir).exit_code, 2);
  std::filesystem::remove_all(dir);
}

TEST(SimulateCliTest, BadConfigExitsWithTwoAndNamesTheField) {
  const std::string dir = FreshDir("simulate-bad");
  {
    std::ofstream f(dir + "/bad.textproto");
    f << "integrator { rtol: 0 }\n";
  }
  const CliResult r = RunDptune("simulate -c " + dir + "/bad.textproto");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(dir + "/bad.textproto: integrator.rtol = 0: must be > 0 and < 1"));
  std::filesystem::remove_all(dir);
}

TEST(SimulateCliTest, BadGainsAndFlagsExitWithTwo) {
  EXPECT_EQ(RunDptune("simulate --gains kq1=-3").exit_code, 2);
  EXPECT_EQ(RunDptune("simulate --controller pid").exit_code, 2);
  EXPECT_EQ(RunDptune("simulate --no-such-flag").exit_code, 2);
  EXPECT_EQ(RunDptune("simulate -c /nonexistent.textproto").exit_code, 2);
}

TEST(SimulateCliTest, HelpWorks) {
  const CliResult r = RunDptune("simulate --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--gains"));
  EXPECT_EQ(RunDptune("--help").exit_code, 0);
}

// Issue 13, item 6: a config with cases is scored over every case as `run` scores a candidate,
// and `--best DIR` replays a run's best on the run's own config: the aggregate is the cost the
// run recorded, bit for bit (both are JSON doubles, printed exactly). `--case` picks one case.
TEST(SimulateCliTest, ACaseConfigIsScoredAsRunScoresItAndBestReplaysTheRun) {
  const std::string dir = FreshDir("simulate-cases");
  std::ifstream paper(DPTUNE_SOURCE_DIR "/configs/paper.textproto");
  std::stringstream text;
  text << paper.rdbuf();
  const std::string base = text.str().substr(0, text.str().find("\noptimizer {"));
  const std::string config = dir + "/cases.textproto";
  std::ofstream(config) << base << R"(
cases { name: "start" }
cases { name: "offset" scenario { initial_q: [5, -5, 1] } }
cost { aggregation: MAX }
optimizer { max_iterations: 3 }
)";
  const CliResult run = RunDptune("run --in-process -q -c " + config + " -o " + dir + "/run");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::ifstream best_file(dir + "/run/best.json");
  const auto best = nlohmann::json::parse(best_file);

  const CliResult all = RunDptune("simulate --json --best " + dir + "/run");
  ASSERT_EQ(all.exit_code, 0) << all.err;
  const auto j = nlohmann::json::parse(all.out);
  EXPECT_EQ(j["cost"], best["cost"]);
  EXPECT_EQ(j["aggregation"], "max");
  ASSERT_EQ(j["cases"].size(), 2u);
  EXPECT_EQ(j["cases"][0]["name"], "start");
  EXPECT_EQ(j["cases"][1]["name"], "offset");
  EXPECT_EQ(j["cost"].get<double>(), std::max(j["cases"][0]["cost"].get<double>(),
                                              j["cases"][1]["cost"].get<double>()));
  EXPECT_EQ(j["cases"][1]["gains"], j["cases"][0]["gains"]);

  const CliResult one = RunDptune("simulate --json --best " + dir + "/run --case offset");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_EQ(nlohmann::json::parse(one.out)["cost"], j["cases"][1]["cost"]);
  const CliResult text_out = RunDptune("simulate -c " + config);
  EXPECT_THAT(text_out.out, HasSubstr("2 cases, cost = max ISE over them"));
  EXPECT_THAT(text_out.out, HasSubstr("case offset"));

  const CliResult no_case = RunDptune("simulate -c " + config + " --case nope");
  EXPECT_EQ(no_case.exit_code, 2);
  EXPECT_THAT(no_case.err, HasSubstr("--case nope: " + config +
                                     " has no such case (its cases: start, offset)"));
  const CliResult output = RunDptune("simulate -c " + config + " -o " + dir + "/sim");
  EXPECT_EQ(output.exit_code, 2);
  EXPECT_THAT(output.err, HasSubstr("has 2 cases: pick one with --case NAME"));
  const CliResult no_best = RunDptune("simulate --best " + dir);
  EXPECT_EQ(no_best.exit_code, 2);
  EXPECT_THAT(no_best.err, HasSubstr(dir + "/config.textproto"));
  std::filesystem::remove_all(dir);
}

// Issue 13, item 8: an episode that starts at its set-point has no step response (its step
// metrics are null, not a 5000 % overshoot of a millimetre "step"), and every episode has its DP
// footprint after settling.
TEST(SimulateCliTest, StationKeepingHasNoStepMetricsButAFootprint) {
  const std::string dir = FreshDir("simulate-station");
  std::ofstream(dir + "/sk.textproto") << R"(
scenario { initial_q: [0, 0, 0] t_final_s: 300 }
disturbance { phase { start_time_s: 0 constant: [0.01, 0.01, 0.001] } }
)";
  const CliResult station = RunDptune("simulate --json -c " + dir + "/sk.textproto");
  ASSERT_EQ(station.exit_code, 0) << station.err;
  const auto s = nlohmann::json::parse(station.out);
  for (const char* axis : {"q1", "q2", "q3"}) {
    EXPECT_EQ(s["axes"][axis]["step"], false) << axis;
    EXPECT_TRUE(s["axes"][axis]["overshoot_pct"].is_null()) << axis;
    EXPECT_TRUE(s["axes"][axis]["settling_time_s"].is_null()) << axis;
  }
  ASSERT_TRUE(s["footprint"].is_object()) << s.dump();
  EXPECT_EQ(s["footprint"]["from_s"], 0.0);
  EXPECT_GT(s["footprint"]["max_position_error_m"].get<double>(), 0.0) << "the load moves it";
  EXPECT_LE(s["footprint"]["radius95_m"].get<double>(),
            s["footprint"]["max_position_error_m"].get<double>());

  // The paper's step: metrics as before, the footprint from the longest settling time on.
  const CliResult step = RunDptune("simulate --json");
  ASSERT_EQ(step.exit_code, 0) << step.err;
  const auto p = nlohmann::json::parse(step.out);
  double settled = 0.0;
  for (const char* axis : {"q1", "q2", "q3"}) {
    EXPECT_EQ(p["axes"][axis]["step"], true) << axis;
    settled = std::max(settled, p["axes"][axis]["settling_time_s"].get<double>());
  }
  EXPECT_NEAR(p["footprint"]["from_s"].get<double>(), settled, 0.01) << "the next 0.01 s sample";
  std::filesystem::remove_all(dir);
}

// Own M and D with sea-state loads but no vessel.particulars: the loads are the supply vessel's,
// and the command says so (issue 16); with particulars it does not.
TEST(SimulateCliTest, OwnVesselWithoutParticularsIsWarnedAbout) {
  const std::string dir = FreshDir("simulate-own-vessel");
  const std::string sea = "scenario { t_final_s: 50 }\n"
                          "disturbance { phase { sea_state { code: 4 wave_direction_deg: 30 } } }\n";
  std::ofstream(dir + "/own.textproto") << "vessel { mass: [2, 0, 0, 0, 3, 0, 0, 0, 0.5] }\n" + sea;
  std::ofstream(dir + "/given.textproto")
      << "vessel { mass: [2, 0, 0, 0, 3, 0, 0, 0, 0.5] particulars { length_m: 40 beam_m: 9 "
         "draught_m: 3 } }\n" + sea;
  const CliResult own = RunDptune("simulate --json -c " + dir + "/own.textproto");
  ASSERT_EQ(own.exit_code, 0) << own.err;
  EXPECT_THAT(own.err, HasSubstr("own.textproto: vessel.mass/damping are not the paper's supply "
                                 "vessel, but its sea-state loads use that vessel's particulars"));
  const CliResult given = RunDptune("simulate --json -c " + dir + "/given.textproto");
  ASSERT_EQ(given.exit_code, 0) << given.err;
  EXPECT_THAT(given.err, ::testing::Not(HasSubstr("particulars")));
  // The smaller vessel feels other loads: another trajectory.
  EXPECT_NE(nlohmann::json::parse(own.out)["ise"], nlohmann::json::parse(given.out)["ise"]);
  std::filesystem::remove_all(dir);
}

TEST(SimulateCliTest, ShippedConfigsAreValid) {
  for (const auto& entry : std::filesystem::directory_iterator(DPTUNE_SOURCE_DIR "/configs")) {
    if (entry.path().extension() != ".textproto") continue;
    // Loading validates every case; under a sanitizer only the first is simulated (the sea-state
    // configs' cases cost ~10 s each there).
    std::string only;
    if (kSanitized) {
      std::ifstream in(entry.path());
      std::stringstream text;
      text << in.rdbuf();
      std::smatch first;
      const std::string s = text.str();
      if (std::regex_search(s, first, std::regex("cases \\{ name: \"([^\"]+)\""))) {
        only = " --case " + first[1].str();
      }
    }
    const CliResult r = RunDptune("simulate --json -c " + entry.path().string() + only);
    EXPECT_EQ(r.exit_code, 0) << entry.path() << ": " << r.err;
  }
}

}  // namespace
}  // namespace dptune::testing
