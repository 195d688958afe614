// `dptune evaluate` as a script drives it: gain sets in on stdin, one JSON line out per input.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"

namespace dptune::testing {
namespace {

using ::testing::HasSubstr;

std::vector<nlohmann::json> JsonLines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

// `dptune evaluate ARGS < input` (the input written to a file first).
CliResult Evaluate(const std::string& args, const std::string& input) {
  const std::string dir = FreshDir("evaluate-input");
  std::ofstream(dir + "/in") << input;
  CliResult r = RunDptune("evaluate " + args + " < " + dir + "/in");
  std::filesystem::remove_all(dir);
  return r;
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
  return fields;
}

// The score of a gain set is the one `dptune run` recorded for the same gains, bit for bit: the
// rows of a run's evaluations.csv fed back in, as objects and as arrays, on 1 and 2 threads.
TEST(EvaluateCliTest, ScoresAreTheRunsBitForBit) {
  const std::string dir = FreshDir("evaluate-run");
  const std::string config = dir + "/config.textproto";
  std::ifstream paper(DPTUNE_SOURCE_DIR "/configs/paper.textproto");
  std::stringstream text;
  text << paper.rdbuf();
  std::string body = text.str();
  body = body.substr(0, body.find("\noptimizer {")) +
         "\noptimizer { swarm_size: 12 max_iterations: 2 cache: false prune: false }\n";
  std::ofstream(config) << body;
  const CliResult run = RunDptune("run --in-process -q --threads 2 -c " + config + " -o " + dir + "/out");
  ASSERT_EQ(run.exit_code, 0) << run.err;

  std::ifstream csv(dir + "/out/evaluations.csv");
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> header = Split(line);
  ASSERT_GE(header.size(), 6u);
  ASSERT_EQ(header[2], "kq1");
  ASSERT_EQ(header[5], "cost");
  std::string objects, arrays;
  std::vector<double> costs;
  while (std::getline(csv, line)) {
    const std::vector<std::string> f = Split(line);
    objects += "{\"kq1\": " + f[2] + ", \"kq2\": " + f[3] + ", \"kq3\": " + f[4] + "}\n";
    arrays += "[" + f[2] + ", " + f[3] + ", " + f[4] + "]\n";
    costs.push_back(std::strtod(f[5].c_str(), nullptr));
  }
  ASSERT_EQ(costs.size(), 24u);
  for (const auto& [args, input] : {std::pair{"--threads 1", objects}, std::pair{"--threads 2", arrays},
                                    std::pair{"--threads 2 --max-batch 5", objects}}) {
    const CliResult r = Evaluate(std::string(args) + " -c " + config, input);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<nlohmann::json> out = JsonLines(r.out);
    ASSERT_EQ(out.size(), costs.size()) << args;
    for (size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i]["line"], i + 1) << args;
      EXPECT_EQ(out[i]["status"], "ok") << args;
      // Exact: both texts are the shortest that read back as the same double.
      EXPECT_EQ(out[i]["cost"].get<double>(), costs[i]) << args << ", line " << i + 1;
    }
  }
  std::filesystem::remove_all(dir);
}

// A bad line gets an error line in its place and the rest go on; the exit code is 0.
TEST(EvaluateCliTest, BadLinesGetErrorLinesInOrder) {
  const std::string good = "{\"kq1\": 10, \"kq2\": 10, \"kq3\": 4.125}";
  const std::string input = good + "\n" +
                            "not json\n"
                            "\n"
                            "{\"kq1\": 10, \"kq2\": 10}\n"
                            "{\"kq1\": 10, \"kq2\": 10, \"kq3\": 4, \"kp1\": 2}\n"
                            "[1, 2]\n"
                            "{\"kq1\": -1, \"kq2\": 10, \"kq3\": 4}\n"
                            "{\"kq1\": \"ten\", \"kq2\": 10, \"kq3\": 4}\n"
                            "42\n" +
                            std::string(70000, ' ') + "\n" +
                            "[10, 10, 4.125]";  // the last line without its newline
  const CliResult r = Evaluate("", input);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<nlohmann::json> out = JsonLines(r.out);
  ASSERT_EQ(out.size(), 10u) << r.out;  // the blank line 3 has no answer
  const std::vector<std::pair<int, std::string>> errors = {
      {2, "not JSON"},
      {4, "missing kq3 (every free gain is needed)"},
      {5, "kp1: not a gain of the search space (kq1, kq2, kq3); the config fixes the others"},
      {6, "an array of 2 values: the search space has 3 gains (kq1, kq2, kq3, in that order)"},
      {7, "kq1 = -1: must be > 0 (the matrix must be positive definite)"},
      {8, "kq1: \"ten\" is not a number"},
      {9, "a gain set is a JSON object ({\"kq1\": ...}) or an array of the values of kq1, kq2, kq3"},
      {10, "longer than 65536 bytes: not a gain set"},
  };
  EXPECT_EQ(out[0]["line"], 1);
  EXPECT_EQ(out[0]["status"], "ok");
  for (size_t k = 0; k < errors.size(); ++k) {
    EXPECT_EQ(out[k + 1]["line"], errors[k].first);
    EXPECT_EQ(out[k + 1]["error"], errors[k].second);
    EXPECT_FALSE(out[k + 1].contains("cost"));
  }
  EXPECT_EQ(out[9]["line"], 11);
  EXPECT_EQ(out[9]["cost"], out[0]["cost"]);  // the object and the array of the same gains
  // simulate scores the same gains the same way.
  const CliResult simulated = RunDptune("simulate --json --gains kq1=10,kq2=10,kq3=4.125");
  ASSERT_EQ(simulated.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(simulated.out)["ise"], out[0]["cost"]);
}

// {"gains", "bound", "id"}: a bound below the cost stops the episode (pruned, a lower bound above
// the bound), one above it changes nothing; id comes back.
TEST(EvaluateCliTest, ABoundPrunesExactlyAndAnIdComesBack) {
  const CliResult full = Evaluate("", "[10, 10, 4.125]\n");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const double cost = JsonLines(full.out).at(0)["cost"].get<double>();
  const std::string low = std::to_string(cost / 2), high = std::to_string(cost * 2);
  const CliResult r = Evaluate(
      "", "{\"gains\": [10, 10, 4.125], \"bound\": " + low + ", \"id\": \"a\"}\n"
          "{\"gains\": {\"kq1\": 10, \"kq2\": 10, \"kq3\": 4.125}, \"bound\": " + high +
          ", \"id\": 7}\n"
          "{\"gains\": [10, 10, 4.125], \"bound\": \"low\"}\n"
          "{\"gains\": [10, 10, 4.125], \"weight\": 1}\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<nlohmann::json> out = JsonLines(r.out);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[0]["id"], "a");
  EXPECT_EQ(out[0]["status"], "pruned");
  EXPECT_GT(out[0]["cost"].get<double>(), std::stod(low));
  EXPECT_LE(out[0]["cost"].get<double>(), cost);
  EXPECT_EQ(out[1]["id"], 7);
  EXPECT_EQ(out[1]["status"], "ok");
  EXPECT_EQ(out[1]["cost"].get<double>(), cost);
  EXPECT_EQ(out[2]["error"], "bound: \"low\" is not a number");
  EXPECT_EQ(out[3]["error"], "weight: not a key of a gain set line (gains, bound, id)");
}

// A caller that writes one line and waits gets its answer before it writes the next (MATLAB's
// and Julia's pipes work this way): no output is held back for a fuller batch.
TEST(EvaluateCliTest, AnswersEachLineWhileItsInputStaysOpen) {
  int to_child[2], from_child[2];
  ASSERT_EQ(::pipe(to_child), 0);
  ASSERT_EQ(::pipe(from_child), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::dup2(to_child[0], 0);
    ::dup2(from_child[1], 1);
    ::close(to_child[1]);
    ::close(from_child[0]);
    ::execl(DPTUNE_BIN, DPTUNE_BIN, "evaluate", "--threads", "1", "--log-level", "warn",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(to_child[0]);
  ::close(from_child[1]);
  std::string received;
  for (const char* gains : {"[1, 2, 3]\n", "[10, 10, 4.125]\n"}) {
    ASSERT_EQ(::write(to_child[1], gains, std::strlen(gains)),
              static_cast<ssize_t>(std::strlen(gains)));
    const size_t lines_before = static_cast<size_t>(std::count(received.begin(), received.end(), '\n'));
    // Wait (up to 2 minutes: a loaded, sanitized machine) for the answer, input still open.
    while (static_cast<size_t>(std::count(received.begin(), received.end(), '\n')) == lines_before) {
      pollfd p{from_child[0], POLLIN, 0};
      ASSERT_EQ(::poll(&p, 1, 120000), 1) << "no answer while stdin stays open";
      char buffer[4096];
      const ssize_t n = ::read(from_child[0], buffer, sizeof buffer);
      ASSERT_GT(n, 0);
      received.append(buffer, static_cast<size_t>(n));
    }
  }
  ::close(to_child[1]);  // end of input: the command exits 0
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ::close(from_child[0]);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::vector<nlohmann::json> out = JsonLines(received);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0]["line"], 1);
  EXPECT_EQ(out[1]["line"], 2);
}

// Several cases and several objectives: the per-case costs and the objectives, as run records.
TEST(EvaluateCliTest, CasesAndObjectivesAreReported) {
  const std::string dir = FreshDir("evaluate-cases");
  const std::string config = dir + "/cases.textproto";
  std::ofstream(config) << R"(
scenario { t_final_s: 100 }
cost { objectives: [ISE, EFFORT] aggregation: MAX }
cases { name: "calm" }
cases { name: "current" disturbance { phase { start_time_s: 0 constant: [0.001, 0.001, 0] } } }
search { name: "kq1" lower: 0.01 upper: 10 }
search { name: "kq3" lower: 0.01 upper: 10 }
)";
  const CliResult r = Evaluate("-c " + config, "{\"kq1\": 2, \"kq3\": 1}\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<nlohmann::json> out = JsonLines(r.out);
  ASSERT_EQ(out.size(), 1u);
  const nlohmann::json& j = out[0];
  ASSERT_TRUE(j.contains("cases")) << j.dump();
  const double calm = j["cases"]["calm"].get<double>(), current = j["cases"]["current"].get<double>();
  EXPECT_EQ(j["cost"].get<double>(), std::max(calm, current));  // MAX aggregation, exact
  EXPECT_EQ(j["objectives"]["ise"], j["cost"]);
  EXPECT_GT(j["objectives"]["effort"].get<double>(), 0.0);
  // simulate over the same cases says the same.
  const CliResult simulated = RunDptune("simulate --json -c " + config + " --gains kq1=2,kq3=1");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  const auto s = nlohmann::json::parse(simulated.out);
  EXPECT_EQ(s["cost"], j["cost"]);
  EXPECT_EQ(s["objectives"]["effort"], j["objectives"]["effort"]);
  std::filesystem::remove_all(dir);
}

// A constrained config (issue 16): each answer says the gain set's violation and whether it is
// feasible, as simulate measures them.
TEST(EvaluateCliTest, AConstrainedConfigSaysWhichGainSetsAreFeasible) {
  const std::string dir = FreshDir("evaluate-constraints");
  const std::string config = dir + "/c.textproto";
  std::ofstream(config) << R"(
scenario { t_final_s: 200 }
thrusters { max_force: [0.5, 0.5, 0.1] }
constraint { kind: THRUSTER_USAGE axis: X max: 1 }
search { name: "kq1" lower: 0.01 upper: 10 }
)";
  const CliResult r = Evaluate("-c " + config, "[0.05]\n[10]\n");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<nlohmann::json> out = JsonLines(r.out);
  ASSERT_EQ(out.size(), 2u);
  // A small K_q asks for little surge force, a large one for more than the thruster gives.
  EXPECT_EQ(out[0]["feasible"], true) << out[0].dump();
  EXPECT_EQ(out[0]["violation"], 0.0);
  EXPECT_EQ(out[1]["feasible"], false) << out[1].dump();
  EXPECT_GT(out[1]["violation"].get<double>(), 0.0);
  const CliResult simulated = RunDptune("simulate --json -c " + config + " --gains kq1=10");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  const auto s = nlohmann::json::parse(simulated.out);
  EXPECT_EQ(s["constraints"]["violation"], out[1]["violation"]);
  EXPECT_EQ(s["constraints"]["measures"][0]["binds"], true);
  std::filesystem::remove_all(dir);
}

TEST(EvaluateCliTest, ABadConfigIsRefusedBeforeAnyInput) {
  const CliResult r = Evaluate("-c /nonexistent/config.textproto", "[1, 2, 3]\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("/nonexistent/config.textproto"));
  EXPECT_TRUE(r.out.empty());
  const CliResult help = RunDptune("evaluate --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("--max-batch"));
}

}  // namespace
}  // namespace dptune::testing
