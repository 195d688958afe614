// `dptune run --in-process` as a user runs it: results, bad input, full disks, signals, resume.
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/sanitized.hpp"

namespace dptune::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The paper's config without its optimizer block (whose fields are the defaults anyway), plus
// `extra` (text format refuses a singular field given twice, so the block is replaced).
// The paper's config with its optimizer block replaced by `extra`; t_final_s: its episodes'
// length instead of 1500 s ("" keeps it), for tests whose point is not the paper's result.
std::string WriteConfig(const std::string& dir, const std::string& extra,
                        const std::string& t_final_s = "") {
  std::ifstream paper(DPTUNE_SOURCE_DIR "/configs/paper.textproto");
  std::stringstream text;
  text << paper.rdbuf();
  std::string config = text.str();
  const size_t optimizer = config.find("\noptimizer {");
  EXPECT_NE(optimizer, std::string::npos);
  config = config.substr(0, optimizer) + "\n" + extra + "\n";
  if (!t_final_s.empty()) {
    const size_t at = config.find("t_final_s: 1500");
    EXPECT_NE(at, std::string::npos);
    config.replace(at, std::string("t_final_s: 1500").size(), "t_final_s: " + t_final_s);
  }
  const std::string path = dir + "/config.textproto";
  std::ofstream(path) << config;
  return path;
}

// Runs `dptune run --in-process -q -c CONFIG -o OUT` in a child process, waits until it has
// checkpointed some iterations and interrupts it with SIGINT. Returns its exit code (-1 if it did
// not exit normally).
int InterruptedRun(const std::string& config, const std::string& out) {
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::execl(DPTUNE_BIN, DPTUNE_BIN, "run", "--in-process", "-q", "-c", config.c_str(), "-o",
            out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until an iteration is checkpointed, then interrupt soon after (episodes in SIMD lanes
  // made the runs short: a 300 ms wait let them finish first).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(out + "/checkpoint.textproto") &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs CONFIG (of `iterations` iterations) whole into DIR/whole, and into DIR/parts interrupted
// by SIGINT: exit 130 (128 + SIGINT, after the final checkpoint), a partial best.json (state
// and stop_detail "interrupted") before the last iteration.
void RunWholeAndInterrupted(const std::string& config, const std::string& dir, int iterations) {
  const CliResult whole = RunDptune("run --in-process -q -c " + config + " -o " + dir + "/whole");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  ASSERT_EQ(InterruptedRun(config, dir + "/parts"), 128 + SIGINT);
  const auto partial = ReadJson(dir + "/parts/best.json");
  EXPECT_EQ(partial["state"], "interrupted");
  EXPECT_EQ(partial["stop_detail"], "interrupted");
  ASSERT_LT(partial["iterations"].get<int>(), iterations)
      << "the run finished before the signal: make it longer";
}

TEST(RunCliTest, PaperRunWritesTheResultsDirectory) {
  const std::string dir = FreshDir("run-paper");
  const CliResult r = RunDptune("run --in-process --seed 3 -o " + dir + "/out");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("best ISE"));
  EXPECT_THAT(r.err, HasSubstr("iter "));  // one progress line per iteration
  const auto best = ReadJson(dir + "/out/best.json");
  EXPECT_EQ(best["stop_reason"], "stall");
  EXPECT_EQ(best["seed"], 3);
  EXPECT_GT(best["cache_hits"].get<int>(), 0);
  // One vocabulary, each counter once (issue 13, item 10): the summary says what best.json says.
  const int64_t episodes = best["episodes"], hits = best["cache_hits"];
  EXPECT_EQ(episodes, best["evaluations"].get<int64_t>()) << "one case: an episode per candidate";
  EXPECT_EQ(best["simulated"].get<int64_t>(), episodes - hits);
  EXPECT_THAT(r.out, HasSubstr(std::to_string(best["evaluations"].get<int64_t>()) +
                               " candidate evaluations, " + std::to_string(episodes) +
                               " episodes (" + std::to_string(hits) + " from the cache, " +
                               std::to_string(episodes - hits) + " simulated)"));
  EXPECT_THAT(r.err, HasSubstr(" from the cache)  simulated "));
  for (const char* f : {"history.csv", "evaluations.csv", "checkpoint.textproto", "metrics.json",
                        "config.textproto", "trajectory_best.csv", "trajectory_baseline.csv"}) {
    EXPECT_TRUE(fs::exists(dir + "/out/" + f)) << f;
  }
  const auto metrics = ReadJson(dir + "/out/metrics.json");
  EXPECT_LT(metrics["best"]["ise"].get<double>(), metrics["baseline"]["ise"].get<double>());
  fs::remove_all(dir);
}

TEST(RunCliTest, BadInputExitsWithTwo) {
  const std::string dir = FreshDir("run-bad");
  EXPECT_EQ(RunDptune("run --in-process --threads 0").exit_code, 2);
  const CliResult bad = RunDptune("run --in-process -c " +
                                  WriteConfig(dir, "optimizer { swarm_size: 1 }") + " -o " + dir +
                                  "/out");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("optimizer.swarm_size = 1: must be in [2, 65536]"));
  const CliResult bounds = RunDptune(
      "run --in-process -o " + dir + "/out2 -c " +
      WriteConfig(dir, "search { name: \"kp1\" lower: 3 upper: 1 }"));
  EXPECT_EQ(bounds.exit_code, 2);
  EXPECT_THAT(bounds.err, HasSubstr("search[3] (kp1).lower = 3: must be < upper = 1"));
  fs::remove_all(dir);
}

TEST(RunCliTest, UnwritableResultsDirectoryFailsAtStart) {
  const std::string dir = FreshDir("run-unwritable");
  std::ofstream(dir + "/file") << "x";
  const CliResult r = RunDptune("run --in-process -o " + dir + "/file/out");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("cannot create results directory"));
  fs::remove_all(dir);
}

// A nearly full file system is refused before any episode runs (a small tmpfs stands in for a
// full disk; skipped where this process may not mount one).
TEST(RunCliTest, FullDiskIsAClearErrorAtStart) {
  const std::string dir = FreshDir("run-fulldisk");
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=4m") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs here (needs root): " << std::strerror(errno);
  }
  const CliResult r = RunDptune("run --in-process -o " + dir + "/out");
  ::umount(dir.c_str());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("MiB free"));
  EXPECT_THAT(r.err, HasSubstr("needed for the results"));
  fs::remove_all(dir);
}

// SIGINT stops the run after the current iteration with a checkpoint and a partial best.json;
// --resume finishes it with the result of an uninterrupted run, bit for bit.
TEST(RunCliTest, InterruptAndResumeGiveTheUninterruptedResult) {
  const std::string dir = FreshDir("run-signal");
  // Long enough that the SIGINT (50 ms after the first checkpoint) lands mid-run; under a
  // sanitizer an iteration is 10-30x slower, so a sixth of the iterations of 300 s episodes
  // still leaves a margin, and the final metrics cost a fifth.
  const int iterations = kSanitized ? 40 : 240;
  const std::string config = WriteConfig(
      dir, "optimizer { max_iterations: " + std::to_string(iterations) +
               " max_stall_iterations: 1000 cache: false }",
      kSanitized ? "300" : "");
  ASSERT_NO_FATAL_FAILURE(RunWholeAndInterrupted(config, dir, iterations));

  const CliResult resumed = RunDptune("run --in-process -q -c " + config + " --resume " + dir + "/parts");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const auto a = ReadJson(dir + "/whole/best.json");
  const auto b = ReadJson(dir + "/parts/best.json");
  EXPECT_EQ(a["cost"], b["cost"]);
  EXPECT_EQ(a["gains"], b["gains"]);
  EXPECT_EQ(a["iterations"], b["iterations"]);
  EXPECT_EQ(b["state"], "finished");
  fs::remove_all(dir);
}

// The same for a multi-objective run (cost.objectives): the resumed run's front (pareto.csv) is
// the uninterrupted run's, byte for byte, and so is its pick.
TEST(RunCliTest, InterruptAndResumeOfAMultiObjectiveRun) {
  const std::string dir = FreshDir("run-signal-mo");
  const std::string config = dir + "/mo.textproto";
  std::ofstream(config) << R"(
scenario { t_final_s: 600 }
cost { objectives: [ISE, EFFORT] }
search { name: "kq1" lower: 0.01 upper: 10 }
search { name: "kq3" lower: 0.01 upper: 10 }
optimizer { swarm_size: 16 max_iterations: )" << (kSanitized ? 60 : 800) << R"( seed: 3 archive_size: 40 }
)";
  ASSERT_NO_FATAL_FAILURE(RunWholeAndInterrupted(config, dir, kSanitized ? 60 : 800));

  // A single-objective config is refused for this checkpoint, before anything is written.
  const std::string scalar = WriteConfig(dir, "optimizer { max_iterations: 3 }");
  const CliResult wrong =
      RunDptune("run --in-process -q -c " + scalar + " --resume " + dir + "/parts");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_THAT(wrong.err, HasSubstr(dir + "/parts/checkpoint.textproto: the checkpoint of a "
                                         "multi-objective (MOPSO, cost.objectives) run"));

  // A multi-objective run's max_iterations is part of its algorithm (the mutation decays over
  // it): another value on resume is refused (issue 13, item 16). A leading 1 makes it longer.
  std::string longer = Slurp(config);
  longer.replace(longer.find("max_iterations: "), std::string("max_iterations: ").size(),
                 "max_iterations: 1");
  std::ofstream(dir + "/mo-longer.textproto") << longer;
  const CliResult extended =
      RunDptune("run --in-process -q -c " + dir + "/mo-longer.textproto --resume " + dir +
                "/parts");
  EXPECT_EQ(extended.exit_code, 2);
  EXPECT_THAT(extended.err,
              HasSubstr("a multi-objective run's mutation decays over max_iterations"));

  // Without -c, the resumed run loads its own config (parts/config.textproto), as the
  // coordinator does: not the paper's, whose checkpoint kind and hash differ.
  const CliResult resumed = RunDptune("run --in-process --resume " + dir + "/parts");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  std::ifstream a_front(dir + "/whole/pareto.csv"), b_front(dir + "/parts/pareto.csv");
  std::stringstream a_text, b_text;
  a_text << a_front.rdbuf();
  b_text << b_front.rdbuf();
  EXPECT_FALSE(a_text.str().empty());
  EXPECT_EQ(a_text.str(), b_text.str());
  const auto a = ReadJson(dir + "/whole/best.json");
  const auto b = ReadJson(dir + "/parts/best.json");
  for (const char* key : {"cost", "gains", "iterations", "evaluations", "cache_hits", "pareto_size"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
  EXPECT_EQ(b["state"], "finished");
  // The summary says what its numbers are (issue 13, item 11): the pick's ISE is not the front's
  // lowest, which the progress lines showed.
  EXPECT_THAT(resumed.out, HasSubstr("ISE of the front's pick (equal weights) "));
  EXPECT_THAT(resumed.out, HasSubstr("Pareto front of " + std::to_string(b["pareto_size"].get<int>()) +
                                     " member(s), lowest ISE on it "));
  EXPECT_THAT(resumed.err, HasSubstr("front's lowest ISE "));
  fs::remove_all(dir);
}

// history.csv without its last column (elapsed_s, the wall time): what two runs share.
std::string HistoryWithoutTime(const std::string& dir) {
  std::stringstream in(Slurp(dir + "/history.csv"));
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

// Issue 13, item 16: a finished run is extended by --resume with a config that changes only its
// stop criteria. The result is that of a run started with them, bit for bit; best.json records
// the change, and the directory takes the new config (a later --resume without -c keeps it).
TEST(RunCliTest, AFinishedRunExtendedByResumeEqualsTheLongerRun) {
  const std::string dir = FreshDir("run-extend");
  for (const char* sub : {"short", "long", "other"}) fs::create_directories(dir + "/" + sub);
  const std::string limits = " max_stall_iterations: 1000 }";
  // 300 s episodes: what is checked is the resume, not the paper's result (5x cheaper under ASan).
  const std::string short_config =
      WriteConfig(dir + "/short", "optimizer { max_iterations: 6" + limits, "300");
  const std::string long_config =
      WriteConfig(dir + "/long", "optimizer { max_iterations: 12" + limits, "300");
  const std::string other_config =
      WriteConfig(dir + "/other", "optimizer { max_iterations: 12 swarm_size: 20" + limits, "300");
  const std::string run = "run --in-process -q -c ";
  ASSERT_EQ(RunDptune(run + short_config + " -o " + dir + "/extended").exit_code, 0);
  ASSERT_EQ(ReadJson(dir + "/extended/best.json")["state"], "finished");
  ASSERT_EQ(RunDptune(run + long_config + " -o " + dir + "/whole").exit_code, 0);

  // Anything else that changes is refused, naming it, and leaves the directory alone.
  const std::string before = Slurp(dir + "/extended/checkpoint.textproto");
  const CliResult other = RunDptune(run + other_config + " --resume " + dir + "/extended");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.err, HasSubstr("checkpoint belongs to another config: " + other_config +
                                   " differs from the run's own config in more than its stop "
                                   "criteria (added: optimizer.swarm_size: 20)"));
  EXPECT_EQ(Slurp(dir + "/extended/checkpoint.textproto"), before);

  const CliResult extended = RunDptune(run + long_config + " --resume " + dir + "/extended");
  ASSERT_EQ(extended.exit_code, 0) << extended.err;
  const auto a = ReadJson(dir + "/whole/best.json");
  const auto b = ReadJson(dir + "/extended/best.json");
  for (const char* key : {"cost", "gains", "iterations", "evaluations", "cache_hits", "state"}) {
    EXPECT_EQ(a[key], b[key]) << key;
  }
  EXPECT_EQ(b["iterations"], 12);
  EXPECT_EQ(Slurp(dir + "/whole/evaluations.csv"), Slurp(dir + "/extended/evaluations.csv"));
  EXPECT_EQ(HistoryWithoutTime(dir + "/whole"), HistoryWithoutTime(dir + "/extended"));
  EXPECT_EQ(a["stop_criteria_changes"], nlohmann::json::array());
  EXPECT_EQ(b["stop_criteria_changes"],
            nlohmann::json::parse(R"([{"iteration": 6, "field": "optimizer.max_iterations",
                                       "from": "6", "to": "12"}])"));
  EXPECT_EQ(Slurp(dir + "/extended/config.textproto"), Slurp(dir + "/whole/config.textproto"));
  // Without -c the run's own (now the longer) config: it is finished, nothing more to do.
  const CliResult again = RunDptune("run --in-process -q --resume " + dir + "/extended");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(ReadJson(dir + "/extended/best.json")["iterations"], 12);
  EXPECT_EQ(ReadJson(dir + "/extended/best.json")["stop_criteria_changes"].size(), 1u);
  fs::remove_all(dir);
}

// --resume-existing (containers and pods that are restarted, issue 13 item 17): -o DIR starts the
// run when DIR holds no checkpoint and continues it when it does.
TEST(RunCliTest, ResumeExistingStartsOrContinuesTheRunInTheDirectory) {
  const std::string dir = FreshDir("run-resume-existing");
  const std::string config = WriteConfig(dir, "optimizer { max_iterations: 3 }");
  const std::string args =
      "run --in-process -c " + config + " -o " + dir + "/out --resume-existing";
  const CliResult first = RunDptune(args);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_THAT(first.err, Not(HasSubstr("resuming")));
  const std::string run_id = ReadJson(dir + "/out/best.json")["run_id"];
  const CliResult again = RunDptune(args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, HasSubstr("run " + run_id + ": resuming at iteration 3"));
  EXPECT_EQ(ReadJson(dir + "/out/best.json")["run_id"], run_id);
  // A directory of an older dptune (its checkpoint named checkpoint.pb) is continued too.
  fs::rename(dir + "/out/checkpoint.textproto", dir + "/out/checkpoint.pb");
  const CliResult old_name = RunDptune(args);
  ASSERT_EQ(old_name.exit_code, 0) << old_name.err;
  EXPECT_THAT(old_name.err, HasSubstr("run " + run_id + ": resuming at iteration 3"));
  EXPECT_THAT(old_name.err, HasSubstr("checkpoint.pb: continued as checkpoint.textproto"));
  EXPECT_TRUE(fs::exists(dir + "/out/checkpoint.textproto"));
  EXPECT_FALSE(fs::exists(dir + "/out/checkpoint.pb"));
  const CliResult alone = RunDptune("run --in-process --resume-existing");
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_THAT(alone.err, HasSubstr("--resume-existing requires --output"));
  fs::remove_all(dir);
}

TEST(RunCliTest, ResumeOfACorruptCheckpointIsRefused) {
  const std::string dir = FreshDir("run-corrupt");
  const std::string config = WriteConfig(dir, "optimizer { max_iterations: 3 }");
  ASSERT_EQ(RunDptune("run --in-process -q -c " + config + " -o " + dir + "/out").exit_code, 0);
  std::ofstream(dir + "/out/checkpoint.textproto") << "swarm { position: [1, 2";
  const CliResult r = RunDptune("run --in-process -q -c " + config + " --resume " + dir + "/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("corrupt or truncated checkpoint"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dptune::testing

namespace dptune::testing {
namespace {

// `dptune best --dir DIR --weights` picks from a multi-objective run's front: weight on ISE alone
// gives the front's lowest ISE, on effort alone its lowest effort.
TEST(BestWeightsCliTest, PicksTheEndsOfTheFrontAndRefusesBadWeights) {
  const std::string dir = FreshDir("best-weights");
  std::ofstream(dir + "/mo.textproto") << R"(
scenario { t_final_s: 600 }
cost { objectives: [ISE, EFFORT] }
search { name: "kq1" lower: 0.01 upper: 10 }
search { name: "kq2" lower: 0.01 upper: 10 }
optimizer { swarm_size: 12 max_iterations: 10 seed: 5 archive_size: 20 }
)";
  ASSERT_EQ(RunDptune("run --in-process -q -c " + dir + "/mo.textproto -o " + dir + "/out").exit_code, 0);
  std::ifstream in(dir + "/out/pareto.csv");
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "index,kq1,kq2,ise,effort");
  double min_ise = INFINITY, min_effort = INFINITY;
  while (std::getline(in, line)) {
    std::vector<double> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(std::stod(x));
    min_ise = std::min(min_ise, f[3]);
    min_effort = std::min(min_effort, f[4]);
  }
  const CliResult ise = RunDptune("best --json --dir " + dir + "/out --weights 1,0");
  ASSERT_EQ(ise.exit_code, 0) << ise.err;
  EXPECT_EQ(nlohmann::json::parse(ise.out)["objective_values"]["ise"].get<double>(), min_ise);
  const CliResult effort = RunDptune("best --json --dir " + dir + "/out --weights 0,1");
  ASSERT_EQ(effort.exit_code, 0) << effort.err;
  EXPECT_EQ(nlohmann::json::parse(effort.out)["objective_values"]["effort"].get<double>(),
            min_effort);
  const CliResult wrong = RunDptune("best --dir " + dir + "/out --weights 1");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("1 weights for 2 objectives"));
  EXPECT_EQ(RunDptune("best --dir " + dir + "/out --weights -1,1").exit_code, 2);
  EXPECT_EQ(RunDptune("best --weights 1,1").exit_code, 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dptune::testing
