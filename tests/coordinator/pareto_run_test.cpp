// A multi-objective run (ISE and control effort): the front it writes is non-dominated and its
// numbers are the episodes' own.
#include <atomic>
#include <filesystem>
#include <initializer_list>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "config/config_proto.hpp"
#include "coordinator/results/checkpoint_file.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/pso/pareto.hpp"
#include "coordinator/tuning_run.hpp"
#include "tests/coordinator/stop_after.hpp"

namespace dptune {
namespace {

namespace fs = std::filesystem;

constexpr char kOptimizer[] = "optimizer { swarm_size: 16 max_iterations: 15 seed: 2 archive_size: 30 }";

// Two gains of the paper's problem on a 600 s scenario, with `cost` and `optimizer` blocks.
RunSetup SetupOf(const std::string& cost, const std::string& optimizer, const std::string& source) {
  auto config = ParseConfigText("scenario { t_final_s: 600 }\n" + cost + R"(
    search { name: "kq1" lower: 0.01 upper: 10 }
    search { name: "kq3" lower: 0.01 upper: 10 }
    )" + optimizer,
                                source);
  EXPECT_TRUE(config.ok()) << config.status().message();
  auto setup = MakeRunSetup(*config, source, std::nullopt);
  EXPECT_TRUE(setup.ok()) << setup.status().message();
  return *setup;
}

RunSetup MultiObjectiveSetup(const std::string& optimizer = kOptimizer) {
  return SetupOf("cost { objectives: [ISE, EFFORT] }", optimizer, "mo.textproto");
}

TEST(ParetoRunTest, FrontIsNonDominatedAndMadeOfRealEpisodes) {
  const RunSetup setup = MultiObjectiveSetup();
  ASSERT_TRUE(setup.multi_objective());
  const fs::path dir = fs::temp_directory_path() / ("dptune-pareto-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  LocalEvaluator local(setup.ScenarioEpisodes(), setup.names, 2);
  TuningRunOptions options;
  options.output_dir = dir.string();
  options.final_metrics = false;
  auto result = RunTuning(setup, local, options, nullptr);
  ASSERT_TRUE(result.ok()) << result.status().message();
  EXPECT_EQ(result->iterations, 15);

  std::ifstream in(dir / "pareto.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "index,kq1,kq3,ise,effort");
  std::vector<std::vector<double>> gains, objectives;
  while (std::getline(in, line)) {
    std::vector<double> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(std::stod(x));
    gains.push_back({f[1], f[2]});
    objectives.push_back({f[3], f[4]});
  }
  ASSERT_GE(objectives.size(), 5u);
  for (size_t i = 0; i < objectives.size(); ++i) {
    if (i > 0) {
      EXPECT_LE(objectives[i - 1][0], objectives[i][0]);  // sorted by ISE ...
      EXPECT_GE(objectives[i - 1][1], objectives[i][1]);  // ... so effort falls along it
    }
    for (size_t j = 0; j < objectives.size(); ++j) {
      EXPECT_FALSE(pso::Dominates(objectives[i], objectives[j])) << i << " dominates " << j;
    }
    const EpisodeOutcome e = EvaluateCandidate(setup.episode, setup.names, gains[i]);
    EXPECT_EQ(e.ise, objectives[i][0]);
    EXPECT_EQ(e.effort, objectives[i][1]);
  }
  // The trade-off is real: the ends of the front differ by a lot in both objectives.
  EXPECT_GT(objectives.back()[0], 2 * objectives.front()[0]);
  EXPECT_GT(objectives.front()[1], 10 * objectives.back()[1]);

  std::ifstream best_in(dir / "best.json");
  const auto best = nlohmann::json::parse(best_in);
  EXPECT_EQ(best["pareto_size"].get<size_t>(), objectives.size());
  const std::vector<double> pick{best["gains"]["kq1"].get<double>(), best["gains"]["kq3"].get<double>()};
  EXPECT_NE(std::find(gains.begin(), gains.end(), pick), gains.end()) << "the pick is on the front";
  fs::remove_all(dir);
}

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("dptune-pareto-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

std::string Slurp(const std::string& path) {
  auto text = ReadFile(path);
  EXPECT_TRUE(text.ok()) << text.status().message();
  return text.ok() ? *text : std::string();
}

// history.csv without its elapsed_s column (wall time differs between runs).
std::string HistoryWithoutTime(const std::string& dir) {
  std::stringstream in(Slurp(dir + "/history.csv"));
  std::string line, out;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    fields.erase(fields.begin() + 5);  // iteration,best,mean,evaluations,cache_hits,[elapsed],front
    for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
    out += "\n";
  }
  return out;
}

// best.json without elapsed_s.
nlohmann::json BestWithoutTime(const std::string& dir) {
  auto best = nlohmann::json::parse(Slurp(dir + "/best.json"));
  best.erase("elapsed_s");
  return best;
}

// checkpoint.textproto without what holds the time: its elapsed_s line, the history_csv digest
// (of rows that end with elapsed_s) and its seal (a hash of the content).
std::string CheckpointWithoutTime(const std::string& dir) {
  std::stringstream in(Slurp(dir + "/checkpoint.textproto"));
  std::string line, out;
  bool in_history_digest = false;
  while (std::getline(in, line)) {
    if (line == "history_csv {") in_history_digest = true;
    const bool skip = in_history_digest || line.rfind("elapsed_s:", 0) == 0 ||
                      line.rfind("# dptune checkpoint", 0) == 0;
    if (in_history_digest && line == "}") in_history_digest = false;
    if (!skip) out += line + "\n";
  }
  return out;
}

using testing::StopAfter;

Expected<TuningResult> RunMo(const RunSetup& setup, const std::string& dir, bool resume,
                             RunObserver* observer = nullptr,
                             const std::atomic<bool>* stop = nullptr) {
  LocalEvaluator local(setup.ScenarioEpisodes(), setup.names, 2);
  TuningRunOptions options;
  options.run_id = "mo";
  options.output_dir = dir;
  options.resume = resume;
  options.stop_requested = stop;
  options.final_metrics = false;
  return RunTuning(setup, local, options, observer);
}

// Stopped after k iterations (as by SIGINT) and resumed from checkpoint.textproto: pareto.csv,
// evaluations.csv, history.csv (but its wall times) and best.json (but elapsed_s) are those of one
// uninterrupted run, byte for byte; the cache counts continue (it is refilled from
// evaluations.csv).
// The run stopped after each k in `stops` and resumed equals one uninterrupted run.
void ExpectResumeEqualsOneRun(const RunSetup& setup, std::initializer_list<int> stops,
                              bool expect_cache_hits) {
  const std::string whole = TempDir("whole"), parts = TempDir("parts");
  auto one = RunMo(setup, whole, false);
  ASSERT_TRUE(one.ok()) << one.status().message();
  ASSERT_EQ(one->iterations, 15);

  for (int k : stops) {
    fs::remove_all(parts);
    std::atomic<bool> stop{false};
    StopAfter stopper(k, stop);
    auto first = RunMo(setup, parts, false, &stopper, &stop);
    ASSERT_TRUE(first.ok()) << first.status().message();
    EXPECT_EQ(first->iterations, k);
    EXPECT_EQ(first->stop_detail, "interrupted");
    const auto partial = nlohmann::json::parse(Slurp(parts + "/best.json"));
    EXPECT_EQ(partial["state"], "interrupted");
    EXPECT_EQ(partial["iterations"], k);
    EXPECT_TRUE(fs::exists(parts + "/pareto.csv")) << "partial results include the front so far";
    const std::string checkpoint = Slurp(parts + "/checkpoint.textproto");
    EXPECT_THAT(checkpoint, ::testing::HasSubstr("mopso {"));
    EXPECT_THAT(checkpoint, ::testing::HasSubstr("iteration: " + std::to_string(k)));
    // A torn tail from the interrupted process (rows past the checkpoint) is dropped on resume.
    std::ofstream(parts + "/evaluations.csv", std::ios::app) << k + 1 << ",0,1,2,3,ok,0,local\n";

    stop = false;
    auto second = RunMo(setup, parts, true, nullptr, &stop);
    ASSERT_TRUE(second.ok()) << second.status().message();
    EXPECT_EQ(second->iterations, 15);
    EXPECT_EQ(second->run_id, "mo");
    EXPECT_EQ(second->evaluations, one->evaluations);
    EXPECT_EQ(second->cache_hits, one->cache_hits) << "k = " << k;
    EXPECT_EQ(second->best_position, one->best_position);
    EXPECT_EQ(Slurp(whole + "/pareto.csv"), Slurp(parts + "/pareto.csv")) << "k = " << k;
    EXPECT_EQ(BestWithoutTime(whole), BestWithoutTime(parts)) << "k = " << k;
    EXPECT_EQ(Slurp(whole + "/evaluations.csv"), Slurp(parts + "/evaluations.csv")) << "k = " << k;
    EXPECT_EQ(HistoryWithoutTime(whole), HistoryWithoutTime(parts)) << "k = " << k;
    EXPECT_EQ(CheckpointWithoutTime(whole), CheckpointWithoutTime(parts)) << "k = " << k;
  }
  if (expect_cache_hits) {
    EXPECT_GT(one->cache_hits, 0) << "the run should revisit candidates, so the refill is tested";
  }
  fs::remove_all(whole);
  fs::remove_all(parts);
}

TEST(ParetoRunTest, StopAndResumeFromCheckpointEqualsOneRun) {
  ExpectResumeEqualsOneRun(MultiObjectiveSetup(), {1, 6}, false);
}

// Inertia 1.5 without mutation drives the particles to the corners of the box: the run revisits
// candidates, and after a resume the cache refilled from evaluations.csv answers them as the
// uninterrupted run's cache did (same cache_hits in history.csv, best.json and the checkpoint).
TEST(ParetoRunTest, ResumeRefillsTheCacheWithEveryObjective) {
  ExpectResumeEqualsOneRun(
      MultiObjectiveSetup("optimizer { swarm_size: 16 max_iterations: 15 seed: 2 archive_size: 30 "
                          "inertia: 1.5 mutation_rate: 0 }"),
      {4}, true);
}

// The scalar config of the same problem: MultiObjectiveSetup without cost.objectives.
RunSetup SingleObjectiveSetup() {
  return SetupOf("", "optimizer { swarm_size: 16 max_iterations: 3 seed: 2 }", "single.textproto");
}

TEST(ParetoRunTest, ResumeRefusesACheckpointOfTheOtherKind) {
  const RunSetup multi = MultiObjectiveSetup();
  const RunSetup single = SingleObjectiveSetup();
  ASSERT_FALSE(single.multi_objective());

  const std::string scalar_dir = TempDir("scalar-kind");
  ASSERT_TRUE(RunMo(single, scalar_dir, false).ok());
  const std::string before = Slurp(scalar_dir + "/history.csv");
  auto refused = RunMo(multi, scalar_dir, true);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(),
              ::testing::HasSubstr(scalar_dir + "/checkpoint.textproto: the checkpoint of a "
                                   "single-objective (PSO) run, but mo.textproto is a "
                                   "multi-objective (MOPSO, cost.objectives) run"));
  EXPECT_EQ(Slurp(scalar_dir + "/history.csv"), before) << "a refused resume changes nothing";

  const std::string mopso_dir = TempDir("mopso-kind");
  std::atomic<bool> stop{false};
  StopAfter stopper(2, stop);
  ASSERT_TRUE(RunMo(multi, mopso_dir, false, &stopper, &stop).ok());
  refused = RunMo(single, mopso_dir, true);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(),
              ::testing::HasSubstr(mopso_dir + "/checkpoint.textproto: the checkpoint of a "
                                   "multi-objective (MOPSO, cost.objectives) run, but "
                                   "single.textproto is a single-objective (PSO) run"));
  fs::remove_all(scalar_dir);
  fs::remove_all(mopso_dir);
}

TEST(ParetoRunTest, ResumeRefusesABrokenMopsoCheckpoint) {
  const RunSetup setup = MultiObjectiveSetup();
  const std::string dir = TempDir("broken");
  std::atomic<bool> stop{false};
  StopAfter stopper(2, stop);
  ASSERT_TRUE(RunMo(setup, dir, false, &stopper, &stop).ok());
  const std::string path = dir + "/checkpoint.textproto";
  const std::string text = Slurp(path);

  // Cut anywhere in the mopso block (the last one): it no longer parses.
  ASSERT_TRUE(WriteFileAtomically(path, text.substr(0, text.size() - 3)).ok());
  auto r = RunMo(setup, dir, true);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr(path + ": corrupt or truncated checkpoint"));
  // Cut before the mopso block: it parses, but holds no swarm.
  ASSERT_TRUE(WriteFileAtomically(path, text.substr(0, text.find("mopso {"))).ok());
  r = RunMo(setup, dir, true);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr(path + ": corrupt or truncated checkpoint"));
  // An edit, however small, breaks the seal.
  std::string shrunk = text;
  const size_t count = shrunk.find("archive_count: ");
  ASSERT_NE(count, std::string::npos);
  shrunk.replace(count, std::string("archive_count: ").size(), "archive_count: 9");
  ASSERT_TRUE(WriteFileAtomically(path, shrunk).ok());
  r = RunMo(setup, dir, true);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr(path + ": corrupt or truncated checkpoint"));
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr("checksum mismatch"));
  // The same edit, sealed again (as if the file had been written that way): complete, but the
  // archive is not the swarm's, and the restore's refusal names the file.
  auto body = UnsealCheckpoint(text, path);
  ASSERT_TRUE(body.ok()) << body.status().message();
  std::string resealed(*body);
  resealed.replace(resealed.find("archive_count: "), std::string("archive_count: ").size(),
                   "archive_count: 9");
  ASSERT_TRUE(WriteFileAtomically(path, SealCheckpoint(resealed)).ok());
  r = RunMo(setup, dir, true);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr(path));
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr("MopsoState.archive_position has"));

  fs::remove_all(dir);
  r = RunMo(setup, dir, true);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), ::testing::HasSubstr("no checkpoint to resume from"));
}

TEST(ParetoRunTest, ObjectivesAreValidated) {
  auto config = ParseConfigText(
      "cost { objectives: [ISE, ISE] } search { name: \"kq1\" lower: 1 upper: 2 }", "t");
  ASSERT_TRUE(config.ok());
  auto setup = MakeRunSetup(*config, "t", std::nullopt);
  ASSERT_FALSE(setup.ok());
  EXPECT_THAT(setup.status().message(), ::testing::HasSubstr("cost.objectives[1] = ise: listed twice"));
}

}  // namespace
}  // namespace dptune
