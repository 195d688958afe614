// Whole tuning runs in one process: determinism, checkpoint/resume, cache, the paper's problem.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "common/hash.hpp"
#include "config/config_proto.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/tuning_run.hpp"
#include "tests/coordinator/stop_after.hpp"
#include "tests/support/temp_dir.hpp"
#include "worker/sim/gains.hpp"

namespace dptune {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) { return testing::TempDir("run", name); }

RunSetup PaperSetup(uint64_t seed, const std::string& extra_optimizer = "") {
  pb::RunConfig config = PaperConfig();
  if (!extra_optimizer.empty()) {
    auto extra = ParseConfigText(extra_optimizer, "test");
    EXPECT_TRUE(extra.ok()) << extra.status().message();
    config.mutable_optimizer()->MergeFrom(extra->optimizer());
  }
  auto setup = MakeRunSetup(config, "paper", seed);
  EXPECT_TRUE(setup.ok()) << setup.status().message();
  return *setup;
}

// history.csv without the elapsed column (wall time differs between runs).
std::string HistoryWithoutTime(const std::string& dir) {
  std::ifstream in(dir + "/history.csv");
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

// evaluations.csv without the cached and worker columns.
std::string EvaluationsCore(const std::string& dir) {
  std::ifstream in(dir + "/evaluations.csv");
  std::string line, out;
  while (std::getline(in, line)) {
    std::string core = line.substr(0, line.rfind(','));
    out += core.substr(0, core.rfind(',')) + "\n";
  }
  return out;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TuningResult RunPaper(const RunSetup& setup, int threads, const std::string& dir,
                 RunObserver* observer = nullptr, bool resume = false,
                 const std::atomic<bool>* stop = nullptr) {
  LocalEvaluator local(setup.episode, setup.names, threads);
  TuningRunOptions options;
  options.run_id = "test";
  options.output_dir = dir;
  options.resume = resume;
  options.stop_requested = stop;
  options.final_metrics = false;
  auto result = RunTuning(setup, local, options, observer);
  EXPECT_TRUE(result.ok()) << result.status().message();
  return result.ok() ? *result : TuningResult{};
}

TEST(TuningRunTest, PaperTuningStopsByStallAndBeatsTheBaseline) {
  // Without pruning, so that every row holds its full cost (the pin below); with pruning (the
  // default) the path is the same, checked at the end.
  const RunSetup setup = PaperSetup(1, "optimizer { prune: false }");
  const std::string dir = TempDir("paper");
  const TuningResult r = RunPaper(setup, 2, dir);
  EXPECT_EQ(r.stop_reason, pso::StopReason::kStall);
  EXPECT_LT(r.iterations, 500);
  const double baseline = sim::RunEpisode(setup.episode).ise;
  EXPECT_LT(r.best_cost, 0.5 * baseline);  // about 1000 vs 5687: the tuning must pay off
  EXPECT_GT(r.cache_hits, 0);              // the swarm collapses on one point
  const auto best = ReadJson(dir + "/best.json");
  for (const char* key : {"run_id", "cost", "gains", "iterations", "evaluations", "cache_hits",
                          "stop_reason", "seed", "elapsed_s"}) {
    EXPECT_TRUE(best.contains(key)) << key;
  }
  EXPECT_EQ(best["stop_reason"], "stall");
  EXPECT_EQ(best["cost"].get<double>(), r.best_cost);
  EXPECT_EQ(best["gains"]["kq1"].get<double>(), r.best_position[0]);
  // It ends on the upper bounds (10, 10, 10), and best.json says so (issue 13, item 7).
  EXPECT_EQ(best["at_bounds"],
            nlohmann::json::parse(R"({"kq1": "upper", "kq2": "upper", "kq3": "upper"})"));
  EXPECT_EQ(r.at_bounds.size(), 3u);
  // The paper's reproduction is pinned bit for bit: every candidate the swarm asked, and its cost.
  // The digest was taken when bound handling, topologies and islands were added (issue 15), whose
  // unset defaults are the paper's rule; it must not change unless the paper's rule does. Re-taken
  // once when the episode's arithmetic was spelt out for SIMD lanes (issue 14): the same 660
  // candidates, every cost within 4e-12 relative of before (best 1003.2849468893545 ->
  // 1003.2849468893553).
  EXPECT_EQ(r.iterations, 22);
  const uint64_t digest = Fnv1a64(EvaluationsCore(dir));
  EXPECT_EQ(digest, 0xae3407c8b15226c6ull) << std::hex << digest;
  const std::string pruned_dir = TempDir("paper-pruned");
  const TuningResult pruned = RunPaper(PaperSetup(1), 2, pruned_dir);
  EXPECT_EQ(pruned.iterations, r.iterations);
  EXPECT_EQ(pruned.best_cost, r.best_cost);
  EXPECT_EQ(pruned.best_position, r.best_position);
  EXPECT_GT(pruned.episodes_pruned, 0);
  EXPECT_LT(pruned.rhs_evaluations, r.rhs_evaluations);
  fs::remove_all(dir);
  fs::remove_all(pruned_dir);
}

// Every candidate ever evaluated lies inside the box (from evaluations.csv).
TEST(TuningRunTest, EveryCandidateIsInsideTheBounds) {
  const RunSetup setup = PaperSetup(3);
  const std::string dir = TempDir("bounds");
  RunPaper(setup, 2, dir);
  std::ifstream in(dir + "/evaluations.csv");
  std::string line;
  std::getline(in, line);
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string field;
    std::getline(fields, field, ',');  // iteration
    std::getline(fields, field, ',');  // particle
    for (int d = 0; d < 3; ++d) {
      std::getline(fields, field, ',');
      const double v = std::stod(field);
      EXPECT_GE(v, 0.001);
      EXPECT_LE(v, 10.0);
    }
    ++rows;
  }
  EXPECT_GT(rows, 30);
  fs::remove_all(dir);
}

TEST(TuningRunTest, SameSeedIsBitIdenticalWithOneOrFourThreads) {
  const RunSetup setup = PaperSetup(42);
  const std::string a = TempDir("t1"), b = TempDir("t4");
  const TuningResult ra = RunPaper(setup, 1, a);
  const TuningResult rb = RunPaper(setup, 4, b);
  EXPECT_EQ(ra.best_cost, rb.best_cost);
  EXPECT_EQ(ra.best_position, rb.best_position);
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_EQ(HistoryWithoutTime(a), HistoryWithoutTime(b));
  EXPECT_EQ(EvaluationsCore(a), EvaluationsCore(b));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(TuningRunTest, DifferentSeedsDiffer) {
  const std::string a = TempDir("s1"), b = TempDir("s2");
  RunPaper(PaperSetup(1), 2, a);
  RunPaper(PaperSetup(2), 2, b);
  EXPECT_NE(EvaluationsCore(a), EvaluationsCore(b));
  fs::remove_all(a);
  fs::remove_all(b);
}

using testing::StopAfter;

TEST(TuningRunTest, StopAndResumeFromCheckpointEqualsOneRun) {
  // No early stall, no cache: 40 full generations, so the resumed part does real work.
  const RunSetup setup = PaperSetup(7, "optimizer { max_iterations: 40 max_stall_iterations: 100 }");
  const std::string whole = TempDir("whole"), parts = TempDir("parts");
  const TuningResult one = RunPaper(setup, 2, whole);
  ASSERT_EQ(one.iterations, 40);

  std::atomic<bool> stop{false};
  StopAfter stopper(13, stop);
  const TuningResult first = RunPaper(setup, 2, parts, &stopper, false, &stop);
  EXPECT_EQ(first.iterations, 13);
  EXPECT_EQ(first.stop_detail, "interrupted");
  EXPECT_EQ(ReadJson(parts + "/best.json")["state"], "interrupted");
  stop = false;
  const TuningResult second = RunPaper(setup, 2, parts, nullptr, /*resume=*/true, &stop);
  EXPECT_EQ(second.iterations, 40);
  EXPECT_EQ(second.best_cost, one.best_cost);
  EXPECT_EQ(second.best_position, one.best_position);
  EXPECT_EQ(second.evaluations, one.evaluations);
  EXPECT_EQ(HistoryWithoutTime(whole), HistoryWithoutTime(parts));
  EXPECT_EQ(EvaluationsCore(whole), EvaluationsCore(parts));
  fs::remove_all(whole);
  fs::remove_all(parts);
}

// An evaluator that gives up in its `fail_at`-th call (1-based), as DdsEvaluator does when a
// signal arrives while no worker can take the iteration's tasks.
class GivesUpAt final : public Evaluator {
 public:
  GivesUpAt(Evaluator& inner, int fail_at) : inner_(inner), fail_at_(fail_at) {}
  Expected<std::vector<EpisodeOutcome>> Evaluate(std::span<const EvaluationJob> jobs) override {
    if (++calls_ == fail_at_) return Unavailable("interrupted while no worker was available");
    return inner_.Evaluate(jobs);
  }
  std::string Describe() const override { return "gives up, " + inner_.Describe(); }

 private:
  Evaluator& inner_;
  int fail_at_;
  int calls_ = 0;
};

// A run stopped inside an iteration has no best.json of its own; ConcludeInterruptedRun writes it
// from the checkpoint of the last whole iteration (state interrupted, no final metrics), with the
// counters and the best a stop between iterations would have written.
TEST(TuningRunTest, ARunStoppedInsideAnIterationIsConcludedFromItsCheckpoint) {
  const RunSetup setup = PaperSetup(7, "optimizer { max_iterations: 40 max_stall_iterations: 100 }");
  const std::string between = TempDir("between"), inside = TempDir("inside");
  std::atomic<bool> stop{false};
  StopAfter stopper(6, stop);
  const TuningResult reference = RunPaper(setup, 1, between, &stopper, false, &stop);
  ASSERT_EQ(reference.iterations, 6);

  LocalEvaluator local(setup.episode, setup.names, 1);
  GivesUpAt gives_up(local, 7);  // the 7th iteration's batch (one batch per iteration)
  TuningRunOptions options;
  options.run_id = "test";
  options.output_dir = inside;
  options.final_metrics = false;
  auto failed = RunTuning(setup, gives_up, options, nullptr);
  ASSERT_FALSE(failed.ok());
  EXPECT_FALSE(fs::exists(inside + "/best.json"));

  auto concluded = ConcludeInterruptedRun(setup, gives_up, options);
  ASSERT_TRUE(concluded.ok()) << concluded.status().message();
  EXPECT_EQ(concluded->iterations, 6);
  const nlohmann::json best = ReadJson(inside + "/best.json");
  const nlohmann::json expected = ReadJson(between + "/best.json");
  EXPECT_EQ(best["state"], "interrupted");
  EXPECT_EQ(best["stop_detail"], "interrupted");
  for (const char* key : {"iterations", "evaluations", "cache_hits", "episodes", "cost", "gains",
                          "rhs_evaluations", "stop_reason", "seed", "run_id"}) {
    EXPECT_EQ(best[key], expected[key]) << key;
  }
  EXPECT_EQ(best["evaluator"], "gives up, " + expected["evaluator"].get<std::string>());
  EXPECT_EQ(HistoryWithoutTime(inside), HistoryWithoutTime(between));
  EXPECT_FALSE(fs::exists(inside + "/metrics.json"));
  fs::remove_all(between);
  fs::remove_all(inside);
}

// Islands (issue 15): 3 swarms of 10 in one run, migrating every 4 iterations. One batch of 30
// candidates per iteration; bit-identical with 1 or 4 threads; a stop and resume equals one run
// (the checkpoint carries every island); history.csv has each island's best. (500 s episodes:
// cheap enough under ASan, long enough that the gains matter.)
TEST(TuningRunTest, IslandsRunAsOneBatchAndResumeBitForBit) {
  pb::RunConfig config = PaperConfig();
  config.mutable_scenario()->set_t_final_s(500);
  auto extra = ParseConfigText("optimizer { islands: 3 migration_interval: 4 swarm_size: 10 "
                               "max_iterations: 12 max_stall_iterations: 100 cache: false }",
                               "test");
  ASSERT_TRUE(extra.ok());
  config.mutable_optimizer()->MergeFrom(extra->optimizer());
  auto made = MakeRunSetup(config, "islands", 5);
  ASSERT_TRUE(made.ok()) << made.status().message();
  const RunSetup& setup = *made;
  const std::string whole = TempDir("isl-whole"), threads = TempDir("isl-t4"),
                    parts = TempDir("isl-parts");
  const TuningResult one = RunPaper(setup, 1, whole);
  EXPECT_EQ(one.iterations, 12);
  EXPECT_EQ(one.evaluations, 12 * 30);
  EXPECT_EQ(HistoryWithoutTime(whole).substr(0, HistoryWithoutTime(whole).find('\n')),
            "iteration,best_cost,mean_cost,evaluations,cache_hits,island0_best_cost,"
            "island1_best_cost,island2_best_cost");
  const TuningResult four = RunPaper(setup, 4, threads);
  EXPECT_EQ(HistoryWithoutTime(whole), HistoryWithoutTime(threads));
  EXPECT_EQ(EvaluationsCore(whole), EvaluationsCore(threads));

  std::atomic<bool> stop{false};
  StopAfter stopper(6, stop);
  EXPECT_EQ(RunPaper(setup, 2, parts, &stopper, false, &stop).iterations, 6);
  stop = false;
  const TuningResult second = RunPaper(setup, 2, parts, nullptr, /*resume=*/true, &stop);
  EXPECT_EQ(second.iterations, 12);
  EXPECT_EQ(second.best_cost, one.best_cost);
  EXPECT_EQ(second.best_position, one.best_position);
  EXPECT_EQ(HistoryWithoutTime(whole), HistoryWithoutTime(parts));
  EXPECT_EQ(EvaluationsCore(whole), EvaluationsCore(parts));

  // The run's best is the best island's; each island's column ends at its own best.
  std::ifstream in(whole + "/history.csv");
  std::string line, last;
  while (std::getline(in, line)) last = line;
  std::vector<double> fields;
  std::stringstream row(last);
  for (std::string field; std::getline(row, field, ',');) fields.push_back(std::stod(field));
  ASSERT_EQ(fields.size(), 9u);
  EXPECT_EQ(fields[1], std::min({fields[5], fields[6], fields[7]}));
  EXPECT_EQ(fields[1], one.best_cost);
  for (const std::string& dir : {whole, threads, parts}) fs::remove_all(dir);
}

TEST(TuningRunTest, IslandOptionsAreChecked) {
  pb::RunConfig config = PaperConfig();
  config.mutable_optimizer()->set_islands(0);
  EXPECT_THAT(MakeRunSetup(config, "i.textproto", std::nullopt).status().message(),
              ::testing::HasSubstr("i.textproto: optimizer.islands = 0: must be in [1, 4096]"));
  config.mutable_optimizer()->set_islands(2);
  config.mutable_optimizer()->set_migration_interval(-1);
  EXPECT_THAT(MakeRunSetup(config, "i.textproto", std::nullopt).status().message(),
              ::testing::HasSubstr("optimizer.migration_interval = -1: must be >= 1"));
  config.mutable_optimizer()->set_migration_interval(3);
  config.mutable_cost()->add_objectives(pb::ISE);
  config.mutable_cost()->add_objectives(pb::EFFORT);
  EXPECT_THAT(MakeRunSetup(config, "i.textproto", std::nullopt).status().message(),
              ::testing::HasSubstr("islands are for single-objective runs"));
}

TEST(TuningRunTest, ResumeRefusesAnotherConfigsCheckpoint) {
  const std::string dir = TempDir("other");
  RunPaper(PaperSetup(1, "optimizer { max_iterations: 3 }"), 2, dir);
  LocalEvaluator local(PaperSetup(2).episode, PaperSetup(2).names, 1);
  TuningRunOptions options;
  options.output_dir = dir;
  options.resume = true;
  auto result = RunTuning(PaperSetup(2, "optimizer { max_iterations: 3 }"), local, options, nullptr);
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), ::testing::HasSubstr("checkpoint belongs to another config"));
  fs::remove_all(dir);
}

TEST(TuningRunTest, ResumeRefusesATruncatedCheckpoint) {
  const std::string dir = TempDir("truncated");
  const RunSetup setup = PaperSetup(1, "optimizer { max_iterations: 3 }");
  RunPaper(setup, 2, dir);
  auto text = ReadFile(dir + "/checkpoint.textproto");
  ASSERT_TRUE(text.ok());
  ASSERT_TRUE(
      WriteFileAtomically(dir + "/checkpoint.textproto", text->substr(0, text->size() / 2)).ok());
  LocalEvaluator local(setup.episode, setup.names, 1);
  TuningRunOptions options;
  options.output_dir = dir;
  options.resume = true;
  auto result = RunTuning(setup, local, options, nullptr);
  ASSERT_FALSE(result.ok());
  EXPECT_THAT(result.status().message(), ::testing::HasSubstr("corrupt or truncated checkpoint"));
  fs::remove_all(dir);
}

// The cache changes what is simulated, never the result.
// (Without pruning, so that every row is a full cost: with it, a cache hit answers with the lower
// bound an earlier episode reached; tests/coordinator/pruning_test.cpp has the cache on and off.)
// 500 s episodes: a third of the paper's cost under the sanitizers, and the swarm still collapses.
TEST(TuningRunTest, ResultsAreUnchangedWithTheCacheOff) {
  const std::string on = TempDir("cache-on"), off = TempDir("cache-off");
  RunSetup cached = PaperSetup(5, "optimizer { prune: false }");
  RunSetup uncached = PaperSetup(5, "optimizer { cache: false prune: false }");
  for (RunSetup* s : {&cached, &uncached}) s->episode.scenario.t_final_s = 500;
  const TuningResult a = RunPaper(cached, 2, on);
  const TuningResult b = RunPaper(uncached, 2, off);
  EXPECT_GT(a.cache_hits, 0);
  EXPECT_EQ(b.cache_hits, 0);
  EXPECT_EQ(a.best_cost, b.best_cost);
  EXPECT_EQ(a.best_position, b.best_position);
  EXPECT_EQ(EvaluationsCore(on), EvaluationsCore(off));
  fs::remove_all(on);
  fs::remove_all(off);
}

TEST(TuningRunTest, InvalidOptimizerOptionsAreRefusedWithTheField) {
  auto bad = [](const std::string& text) {
    pb::RunConfig config = PaperConfig();
    auto extra = ParseConfigText(text, "t");
    EXPECT_TRUE(extra.ok());
    config.mutable_optimizer()->MergeFrom(extra->optimizer());
    auto setup = MakeRunSetup(config, "my.textproto", std::nullopt);
    EXPECT_FALSE(setup.ok()) << text;
    return setup.ok() ? std::string() : setup.status().message();
  };
  using ::testing::HasSubstr;
  EXPECT_THAT(bad("optimizer { swarm_size: 1 }"),
              HasSubstr("my.textproto: optimizer.swarm_size = 1: must be in [2, 65536]"));
  EXPECT_THAT(bad("optimizer { inertia: nan }"), HasSubstr("optimizer.inertia"));
  EXPECT_THAT(bad("optimizer { c1: inf }"), HasSubstr("optimizer.c1"));
  EXPECT_THAT(bad("optimizer { max_iterations: 0 }"), HasSubstr("optimizer.max_iterations"));
  EXPECT_THAT(bad("optimizer { max_stall_iterations: 0 }"), HasSubstr("optimizer.max_stall_iterations"));
  EXPECT_THAT(bad("optimizer { function_tolerance: -1 }"), HasSubstr("optimizer.function_tolerance"));
  EXPECT_THAT(bad("optimizer { variant: MATLAB topology: RING }"),
              HasSubstr("optimizer.topology = RING: the MATLAB variant draws its own"));
  // Open enums: a config text with `variant: 77` is refused by the parser (config_test); one built
  // in code reaches the set-up, which runs the same check.
  auto refused = [](auto set) {
    pb::RunConfig config = PaperConfig();
    set(*config.mutable_optimizer());
    auto setup = MakeRunSetup(config, "code", std::nullopt);
    return setup.ok() ? std::string("accepted") : setup.status().message();
  };
  EXPECT_THAT(refused([](pb::Optimizer& o) { o.set_variant(static_cast<pb::PsoVariant>(77)); }),
              HasSubstr("code: optimizer.variant = 77: not a value of PsoVariant (GBEST, MATLAB)"));
  EXPECT_THAT(refused([](pb::Optimizer& o) {
                o.set_initial_velocity(static_cast<pb::InitialVelocity>(9));
              }),
              HasSubstr("optimizer.initial_velocity = 9"));
  EXPECT_THAT(refused([](pb::Optimizer& o) { o.set_bounds(static_cast<pb::BoundHandling>(77)); }),
              HasSubstr("optimizer.bounds = 77: not a value of BoundHandling (CLAMP, REFLECT, "
                        "RANDOM_BACK)"));
  EXPECT_THAT(refused([](pb::Optimizer& o) { o.set_topology(static_cast<pb::Topology>(-3)); }),
              HasSubstr("optimizer.topology = -3"));
}

TEST(TuningRunTest, BoundsAndTopologyReachTheSwarm) {
  const RunSetup setup = PaperSetup(1, "optimizer { bounds: REFLECT topology: RING }");
  EXPECT_EQ(setup.swarm.bound_handling, pso::BoundHandling::kReflect);
  EXPECT_EQ(setup.swarm.topology, pso::Topology::kRing);
  const RunSetup random = PaperSetup(1, "optimizer { bounds: RANDOM_BACK topology: RANDOM }");
  EXPECT_EQ(random.swarm.bound_handling, pso::BoundHandling::kRandomBack);
  EXPECT_EQ(random.swarm.topology, pso::Topology::kRandom);
  // The MATLAB variant may name the neighbourhoods it has.
  EXPECT_EQ(PaperSetup(1, "optimizer { variant: MATLAB topology: RANDOM }").swarm.variant,
            pso::Variant::kMatlab);
}

TEST(TuningRunTest, EmptySearchSpaceIsRefused) {
  pb::RunConfig config = PaperConfig();
  config.clear_search();
  auto setup = MakeRunSetup(config, "x.textproto", std::nullopt);
  ASSERT_FALSE(setup.ok());
  EXPECT_THAT(setup.status().message(), ::testing::HasSubstr("x.textproto: search: no free gains"));
}

// Gains on a bound of the box (issue 13, item 7): within 1e-9 of the box's width, by side, in
// search order; best.json lists them.
TEST(TuningRunTest, GainsOnTheBoundsAreNamed) {
  const RunSetup setup = PaperSetup(1);
  ASSERT_EQ(setup.names, (std::vector<std::string>{"kq1", "kq2", "kq3"}));
  const double lo = setup.bounds.lower[0], hi = setup.bounds.upper[0];
  const double width = hi - lo;
  const auto at = GainsAtBounds(setup, {hi, lo + 0.5e-9 * width, lo + 2e-9 * width});
  ASSERT_EQ(at.size(), 2u);
  EXPECT_EQ(at[0].name, "kq1");
  EXPECT_STREQ(at[0].side, "upper");
  EXPECT_EQ(at[1].name, "kq2");
  EXPECT_STREQ(at[1].side, "lower");
  EXPECT_TRUE(GainsAtBounds(setup, {(lo + hi) / 2, (lo + hi) / 2, (lo + hi) / 2}).empty());
  EXPECT_EQ(AtBoundsAdvice({}), "");
  EXPECT_THAT(AtBoundsAdvice(at), ::testing::HasSubstr(
                                      "2 gain(s) ended on a bound of the search box: kq1 (upper), "
                                      "kq2 (lower). The box, not the physics, chose them"));
}

// Every shipped config can be tuned (`dptune run -c` it), except paper-original, which is for
// `simulate` and says so (issue 13, item 13).
TEST(TuningRunTest, ShippedConfigsAreRunnableOrSaySimulate) {
  int configs = 0;
  for (const auto& entry : fs::directory_iterator(std::string(DPTUNE_SOURCE_DIR) + "/configs")) {
    if (entry.path().extension() != ".textproto") continue;
    ++configs;
    auto setup = LoadRunSetup(entry.path().string(), std::nullopt);
    if (entry.path().stem() == "paper-original") {
      ASSERT_FALSE(setup.ok());
      EXPECT_EQ(setup.status().code(), StatusCode::kInvalidArgument);
      EXPECT_THAT(setup.status().message(),
                  ::testing::HasSubstr("or run the config's own gains with `dptune simulate -c"));
      continue;
    }
    ASSERT_TRUE(setup.ok()) << entry.path() << ": " << setup.status().message();
  }
  EXPECT_GE(configs, 6);
}

// A search over K_q with the original controller (which has none) is refused (issue 13, item 14:
// tuned gains that have no effect); the gain rule itself is GainAffects.
TEST(TuningRunTest, SearchingGainsTheControllerIgnoresIsRefused) {
  pb::RunConfig config = PaperConfig();
  config.mutable_controller()->set_kind(pb::ORIGINAL);
  auto setup = MakeRunSetup(config, "orig.textproto", std::nullopt);
  ASSERT_FALSE(setup.ok());
  EXPECT_EQ(setup.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(setup.status().message(),
              ::testing::HasSubstr("search[0] (kq1): the original controller has no K_q"));
  EXPECT_FALSE(sim::GainAffects(sim::ControllerKind::kOriginal, "kq2"));
  EXPECT_TRUE(sim::GainAffects(sim::ControllerKind::kOriginal, "kp2"));
  EXPECT_TRUE(sim::GainAffects(sim::ControllerKind::kModified, "kq2"));
}

}  // namespace
}  // namespace dptune

