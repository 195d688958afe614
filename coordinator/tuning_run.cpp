#include "coordinator/tuning_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>

#include <nlohmann/json.hpp>

#include "checkpoint.pb.h"
#include "common/files.hpp"
#include "common/logging.hpp"
#include "coordinator/caching_evaluator.hpp"
#include "coordinator/results/best_record.hpp"
#include "coordinator/results/checkpoint_file.hpp"
#include "coordinator/results/history_csv.hpp"
#include "coordinator/results/results_dir.hpp"
#include "coordinator/run_optimizer.hpp"
#include "coordinator/scoring.hpp"
#include "worker/episode_summary.hpp"
#include "worker/sim/gains.hpp"

namespace dptune {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A run whose first iteration has no finite cost at all cannot learn: PSO compares costs, and
// every candidate's is infinite. That is the config's doing (an integrator budget too small for
// the episode, a box where every candidate diverges), so the run stops after that iteration with
// InvalidArgument (exit 2) naming the failures and the fix, instead of grinding on for hours.
Status CheckTheSearchCanLearn(const RunSetup& setup, int iteration,
                              const std::vector<ScoredCandidate>& scored) {
  if (iteration != 1 || scored.empty()) return Status::Ok();
  std::map<sim::EpisodeStatus, int> failures;
  for (const ScoredCandidate& c : scored) {
    if (std::isfinite(c.objectives[0])) return Status::Ok();
    ++failures[c.status];
  }
  std::string counts;
  for (const auto& [status, n] : failures) {
    counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + sim::ToString(status);
  }
  const std::string fix =
      failures.count(sim::EpisodeStatus::kTooManySteps) != 0
          ? "raise integrator.max_steps (now " +
                std::to_string(setup.episode.integrator.max_steps) +
                "), relax integrator.rtol/atol, shorten the scenario, or change the search box"
          : "change the search box or the scenario";
  return InvalidArgument(setup.source + ": no candidate of iteration 1 has a finite cost (of " +
                         std::to_string(scored.size()) + " candidates: " + counts +
                         "), so the swarm has nothing to compare and cannot learn: " + fix +
                         ". The run stops here (evaluations.csv holds the candidates)");
}

void SetStopCriteriaChanges(const std::vector<StopCriterionChange>& changes,
                            pb::Checkpoint* checkpoint) {
  checkpoint->clear_stop_criteria_changes();
  for (const StopCriterionChange& c : changes) {
    pb::StopCriterionChange* out = checkpoint->add_stop_criteria_changes();
    out->set_iteration(c.iteration);
    out->set_field(c.field);
    out->set_from(c.from);
    out->set_to(c.to);
  }
}

pb::Checkpoint MakeCheckpoint(const TuningResult& result, const RunSetup& setup,
                              const RunOptimizer& optimizer, int64_t evaluations,
                              int64_t cache_hits, double elapsed_s) {
  pb::Checkpoint checkpoint;
  SetStopCriteriaChanges(result.stop_criteria_changes, &checkpoint);
  checkpoint.set_run_id(result.run_id);
  checkpoint.set_rhs_evaluations(result.rhs_evaluations);
  checkpoint.set_episodes_pruned(result.episodes_pruned);
  checkpoint.set_config_hash(setup.config_hash);
  checkpoint.set_seed(setup.multi_objective() ? setup.mopso.seed : setup.swarm.seed);
  optimizer.SaveState(&checkpoint);
  checkpoint.set_evaluations(evaluations);
  checkpoint.set_cache_hits(cache_hits);
  checkpoint.set_elapsed_s(elapsed_s);
  checkpoint.set_written_by("dptune 0.1.0");
  checkpoint.set_format(kCheckpointFormat);
  return checkpoint;
}

// Refills the evaluation cache from evaluations.csv after a resume, so that a resumed run
// simulates (and counts cache hits) exactly as the uninterrupted one. The file keeps the ISE of
// every (candidate, scenario), so this works for ISE runs (the paper's), and every objective of a
// one-scenario multi-objective run; otherwise (another single objective, or several objectives
// over several scenarios) the resumed run simulates again (same results, fewer cache hits). Rows
// that do not parse are skipped: the cache only saves work, it never decides a result.
void RefillCache(const std::string& path, const RunSetup& setup, CachingEvaluator& cache) {
  const size_t scenarios = setup.scenarios.size();
  const bool all_objectives = setup.multi_objective() && scenarios == 1;
  if (setup.objectives != std::vector<Objective>{Objective::kIse} && !all_objectives) return;
  // A row keeps the candidate's total violation, not each case's: a constrained run simulates
  // again after a resume (the same results, fewer cache hits).
  if (setup.constrained()) return;
  const results::EvaluationsCsv layout = EvaluationsCsvOf(setup);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    auto row = layout.ParseRow(line);
    if (!row.ok()) continue;
    if (all_objectives) {
      // One scenario: the row's status is the episode's, its objective columns its values.
      EpisodeOutcome e;
      e.status = row->status;
      for (size_t k = 0; k < setup.objectives.size(); ++k) {
        const double v = row->objectives[k];
        switch (setup.objectives[k]) {
          case Objective::kIse: e.ise = v; break;
          case Objective::kIae: e.iae = v; break;
          case Objective::kItae: e.itae = v; break;
          case Objective::kEffort: e.effort = v; break;
        }
      }
      e.cost = e.status == sim::EpisodeStatus::kOk ? e.ise
                                                   : std::numeric_limits<double>::infinity();
      e.worker = row->worker;
      cache.Insert({row->gains, 0}, e);
      continue;
    }
    // A pruned row's finite costs are lower bounds (each case's, where it stopped or ended): they
    // go back as pruned entries, as the live cache keeps them (CachingEvaluator::MarkPruned).
    const bool pruned = row->status == sim::EpisodeStatus::kPruned;
    for (size_t s = 0; s < scenarios; ++s) {
      EpisodeOutcome e;
      e.cost = scenarios > 1 ? row->case_costs[s] : row->cost;
      e.status = std::isfinite(e.cost)
                     ? (pruned ? sim::EpisodeStatus::kPruned : sim::EpisodeStatus::kOk)
                 : row->status != sim::EpisodeStatus::kOk && !pruned ? row->status
                                                                     : sim::EpisodeStatus::kDiverged;
      e.ise = e.cost;
      e.worker = row->worker;
      cache.Insert({row->gains, static_cast<int>(s)}, e);
    }
  }
}

results::BestRecord MakeBestRecord(const TuningResult& r, const RunSetup& setup, bool finished) {
  results::BestRecord b;
  b.run_id = r.run_id;
  b.cost = r.best_cost;
  for (size_t i = 0; i < r.names.size() && i < r.best_position.size(); ++i) {
    b.gains.emplace_back(r.names[i], r.best_position[i]);
  }
  b.iterations = r.iterations;
  b.evaluations = r.evaluations;
  b.cache_hits = r.cache_hits;
  // Episodes: one per (candidate, scenario); cache hits count episodes too.
  b.episodes = r.evaluations * static_cast<int64_t>(setup.scenarios.size());
  b.simulated = b.episodes - r.cache_hits;
  b.rhs_evaluations = r.rhs_evaluations;
  b.episodes_pruned = r.episodes_pruned;
  for (const ScenarioSpec& s : setup.scenarios) b.scenarios.push_back(s.name);
  b.aggregation = std::string(ToString(setup.aggregation));
  for (Objective o : setup.objectives) b.objectives.push_back(std::string(ToString(o)));
  b.stop_reason = finished ? std::string(pso::ToString(r.stop_reason)) : "running";
  for (const GainAtBound& g : r.at_bounds) b.at_bounds.emplace_back(g.name, g.side);
  // The best's cost per case, once the run has finished (scored with the final metrics).
  for (const auto& [name, cost] : r.best_cases) b.cases.push_back({name, cost});
  for (const StopCriterionChange& c : r.stop_criteria_changes) {
    b.stop_criteria_changes.push_back({c.iteration, c.field, c.from, c.to});
  }
  b.stop_detail = r.stop_detail;
  if (setup.constrained()) b.constraints = r.constraints;
  b.seed = r.seed;
  b.elapsed_s = r.elapsed_s;
  b.evaluator = r.evaluator;
  b.config_hash = std::to_string(setup.config_hash);
  b.controller = sim::ToString(setup.episode.controller.kind);
  // An unfinished run that a signal stopped (its process ended) is "interrupted", not "running".
  b.state = finished ? "finished" : r.stop_detail == "interrupted" ? "interrupted" : "running";
  return b;
}

// The baseline (the config's own gains) and the best, each scored exactly as the run scores a
// candidate: every case, aggregated the run's way (issue 13, item 5).
struct FinalScores {
  GainSetScore baseline;
  GainSetScore best;
};

FinalScores ScoreBaselineAndBest(const RunSetup& setup, const TuningResult& r) {
  Scoring scoring{setup.scenarios, setup.objectives, setup.aggregation, setup.config_text};
  FinalScores scores;
  scores.baseline = ScoreGainSet(scoring);
  for (ScenarioSpec& s : scoring.scenarios) {
    sim::SetGains(s.episode.controller.gains, r.names, r.best_position);
  }
  scores.best = ScoreGainSet(scoring);
  return scores;
}

// best.json "constraints" of a gain set (the best): feasible, the total violation and, per case,
// each constraint's measure as the search measured it (EpisodeSummary::constraints).
nlohmann::json ConstraintsJson(const GainSetScore& score) {
  nlohmann::json cases = nlohmann::json::array();
  double total = 0.0;
  bool measured = true;
  for (const CaseScore& c : score.cases) {
    const std::vector<sim::Constraint>& constraints = c.summary.spec.constraints;
    measured = measured && c.summary.constraints.size() == constraints.size();
    total += sim::TotalViolation(c.summary.constraints);
    cases.push_back(
        {{"name", c.name}, {"measures", ConstraintsToJson(constraints, c.summary.constraints)}});
  }
  return {{"feasible", measured && total == 0.0},
          {"violation", measured ? nlohmann::json(total) : nlohmann::json()},
          {"cases", std::move(cases)}};
}

// The simulation rate of IterationReport::simulated_per_s: measured from the end of the
// session's first iteration, so that waiting for workers to join does not lower it.
class SimulationRate {
 public:
  /// now: the run's elapsed time; simulated: episodes simulated by this process so far.
  double Update(double session_start, double now, int64_t simulated) {
    if (first_end_ < 0.0) {
      first_end_ = now;
      first_simulated_ = simulated;
      return now > session_start ? static_cast<double>(simulated) / (now - session_start) : 0.0;
    }
    if (now <= first_end_) return 0.0;
    return static_cast<double>(simulated - first_simulated_) / (now - first_end_);
  }

 private:
  double first_end_ = -1.0;
  int64_t first_simulated_ = 0;
};

// Fills the counters of an iteration report (see IterationReport).
void SetCounters(IterationReport& report, const RunSetup& setup, int64_t evaluations,
                 int64_t cache_hits) {
  report.evaluations = evaluations;
  report.episodes = evaluations * static_cast<int64_t>(setup.scenarios.size());
  report.cache_hits = cache_hits;
  report.simulated = report.episodes - cache_hits;
}

// The final scores, and the best's cost per case into the result (best.json "cases").
FinalScores FinalizeScores(const RunSetup& setup, TuningResult& result) {
  FinalScores scores = ScoreBaselineAndBest(setup, result);
  if (setup.constrained()) result.constraints = ConstraintsJson(scores.best);
  result.best_cases.clear();
  for (const CaseScore& c : scores.best.cases) {
    result.best_cases.emplace_back(c.name, c.objectives.front());
  }
  return scores;
}

// The trajectory for plots, on a 0.1 s grid (the metrics use the full 0.01 s grid).
sim::Trajectory Thin(const sim::Trajectory& in) { return EverySample(in, 10); }

// metrics.json: "baseline" and "best" (the first case's episodes, as before cases existed),
// "aggregate" (the cost of each, as the run scores it) and "cases" (each case's pair); the
// trajectories of the first case in trajectory_{baseline,best}.csv, of case k >= 1 in
// trajectory_{baseline,best}_case<k>.csv.
Status WriteFinalMetrics(const fs::path& dir, const RunSetup& setup, const FinalScores& scores) {
  const Scoring scoring{setup.scenarios, setup.objectives, setup.aggregation, setup.config_text};
  nlohmann::json metrics;
  metrics["baseline"] = SummaryToJson(scores.baseline.cases.front().summary);
  metrics["best"] = SummaryToJson(scores.best.cases.front().summary);
  metrics["aggregate"] = {{"objective", std::string(ToString(setup.objectives.front()))},
                          {"aggregation", std::string(ToString(setup.aggregation))},
                          {"cases", setup.scenarios.size()},
                          {"baseline", NumberOrNull(scores.baseline.cost())},
                          {"best", NumberOrNull(scores.best.cost())}};
  const nlohmann::json baseline_cases = CasesToJson(scores.baseline, scoring);
  const nlohmann::json best_cases = CasesToJson(scores.best, scoring);
  metrics["trajectory_units"] = TrajectoryUnitsJson(setup.scenarios.front().episode.units);
  metrics["cases"] = nlohmann::json::array();
  for (size_t k = 0; k < setup.scenarios.size(); ++k) {
    metrics["cases"].push_back({{"name", setup.scenarios[k].name},
                                {"weight", setup.scenarios[k].weight},
                                {"baseline", baseline_cases[k]},
                                {"best", best_cases[k]}});
  }
  if (Status s = WriteFileAtomically((dir / "metrics.json").string(), metrics.dump(2) + "\n");
      !s.ok()) {
    return s;
  }
  for (size_t k = 0; k < setup.scenarios.size(); ++k) {
    const std::string suffix = k == 0 ? "" : "_case" + std::to_string(k);
    using Named = std::pair<const char*, const GainSetScore*>;
    for (const auto& [name, score] :
         {Named{"baseline", &scores.baseline}, Named{"best", &scores.best}}) {
      const fs::path path = dir / ("trajectory_" + std::string(name) + suffix + ".csv");
      const sim::Trajectory& trajectory = score->cases[k].summary.result.trajectory;
      if (Status s = WriteTrajectoryCsv(path.string(), Thin(trajectory)); !s.ok()) {
        return s;
      }
    }
  }
  return Status::Ok();
}

// The optimiser a run starts from: a new one of the config's kind, or after a resume the one of
// DIR's checkpoint, with the checkpoint.
struct StartingRun {
  pb::Checkpoint checkpoint;
  /// What this resume changes in the stop criteria (the checkpoint's config differs from the
  /// run's in these only); empty for the run's own config.
  std::vector<StopCriterionChange> changes;
  std::unique_ptr<RunOptimizer> optimizer;
};

std::string RunKind(bool multi_objective) {
  return multi_objective ? "multi-objective (MOPSO, cost.objectives)" : "single-objective (PSO)";
}

// The checkpoint of DIR, checked whole (before a coordinator publishes anything on DDS): it
// parses, it is complete (it has a swarm state and written_by, and its evaluation count agrees
// with its iterations), it is of this run's kind (single- or multi-objective), it belongs to this
// config, and the optimiser restores. Otherwise InvalidArgument (exit 2) naming the file and what
// is wrong: a refused checkpoint is never half-used.
Expected<StartingRun> RestoreCheckpointFile(std::string_view file, const std::string& path,
                                            const RunSetup& setup) {
  auto parsed = ParseCheckpointFile(file, path);
  if (!parsed.ok()) return parsed.status();
  StartingRun restored;
  pb::Checkpoint& checkpoint = restored.checkpoint;
  checkpoint = std::move(*parsed);
  const bool multi_objective = checkpoint.has_mopso();
  if (multi_objective != setup.multi_objective()) {
    return InvalidArgument(path + ": the checkpoint of a " + RunKind(multi_objective) +
                           " run, but " + setup.source + " is a " +
                           RunKind(setup.multi_objective()) +
                           " run; refusing to resume from it (resume with the run's own config, "
                           "DIR/config.textproto, the default of --resume without -c)");
  }
  if (checkpoint.config_hash() != setup.config_hash) {
    // Another config may only change the stop criteria (issue 13, item 16): it is compared with
    // the run's own, DIR/config.textproto, which must be the checkpoint's.
    const fs::path own_path = fs::path(path).parent_path() / "config.textproto";
    auto own = LoadRunSetup(own_path.string(), std::nullopt);
    if (!own.ok() || own->config_hash != checkpoint.config_hash()) {
      return InvalidArgument(path + ": checkpoint belongs to another config (hash " +
                             std::to_string(checkpoint.config_hash()) + ", " + setup.source +
                             " has " + std::to_string(setup.config_hash) +
                             "); resume with the run's own config (DIR/config.textproto, the "
                             "default of --resume without -c)" +
                             (own.ok() ? std::string()
                                       : "; " + own_path.string() + " cannot be compared: " +
                                             own.status().message()));
    }
    auto changes = StopCriteriaChanges(*own, setup);
    if (!changes.ok()) {
      return InvalidArgument(path + ": checkpoint belongs to another config: " +
                             changes.status().message());
    }
    restored.changes = std::move(*changes);
  }
  auto optimizer = RestoreRunOptimizer(setup, checkpoint);
  if (!optimizer.ok()) return InvalidArgument(optimizer.status().WithContext(path).message());
  restored.optimizer = std::move(*optimizer);
  const int iteration = restored.optimizer->iteration();
  const int candidates = restored.optimizer->candidates_per_iteration();
  if (checkpoint.evaluations() != static_cast<int64_t>(iteration) * candidates) {
    return InvalidArgument(path + ": corrupt checkpoint: " +
                           std::to_string(checkpoint.evaluations()) + " evaluations after " +
                           std::to_string(iteration) + " iterations of " +
                           std::to_string(candidates) + " particles; refusing to "
                           "resume from it");
  }
  return restored;
}

Expected<StartingRun> RestoreCheckpoint(const std::string& dir, const RunSetup& setup) {
  const std::string path = results::ResultsDir::CheckpointPathIn(dir);
  auto file = ReadFile(path);
  if (!file.ok()) return InvalidArgument(path + ": no checkpoint to resume from");
  return RestoreCheckpointFile(*file, path, setup);
}

Expected<StartingRun> StartRun(const std::string& dir, const RunSetup& setup, bool resume) {
  if (resume) return RestoreCheckpoint(dir, setup);
  auto optimizer = MakeRunOptimizer(setup);
  if (!optimizer.ok()) return optimizer.status();
  StartingRun fresh;
  fresh.optimizer = std::move(*optimizer);
  return fresh;
}

// The counters a run continues from: zero for a fresh run, the checkpoint's after a resume.
struct RunCounters {
  int64_t evaluations = 0;
  int64_t hits_before = 0;
  double elapsed_before = 0.0;
};

// What a resumed run takes from its checkpoint: its run id, counters and stop-criteria changes.
// Refuses another --run-id (a resumed run keeps its id).
Status ContinueFromCheckpoint(const std::string& dir, const StartingRun& started,
                              TuningResult& result, RunCounters& counters) {
  const pb::Checkpoint& checkpoint = started.checkpoint;
  if (!result.run_id.empty() && !checkpoint.run_id().empty() &&
      result.run_id != checkpoint.run_id()) {
    return InvalidArgument("--run-id " + result.run_id + ": " +
                           results::ResultsDir::CheckpointPathIn(dir) + " is of run " +
                           checkpoint.run_id() +
                           " (a resumed run keeps its id; leave --run-id out)");
  }
  if (!checkpoint.run_id().empty()) result.run_id = checkpoint.run_id();
  counters.evaluations = checkpoint.evaluations();
  counters.hits_before = checkpoint.cache_hits();
  counters.elapsed_before = checkpoint.elapsed_s();
  result.rhs_evaluations = checkpoint.rhs_evaluations();
  result.episodes_pruned = checkpoint.episodes_pruned();
  for (const pb::StopCriterionChange& c : checkpoint.stop_criteria_changes()) {
    result.stop_criteria_changes.push_back({c.iteration(), c.field(), c.from(), c.to()});
  }
  return Status::Ok();
}

// Continues the files of a resumed run: both CSVs checked against the checkpoint and cut back
// to it (ResultsDir::Resume); a new config (new stop criteria) written with a checkpoint that
// says so at once; the cache refilled from the rows the checkpoint vouches for.
Status ResumeResults(results::ResultsDir& dir, const RunSetup& setup, const StartingRun& started,
                     const std::string& history_header, CachingEvaluator& cached,
                     TuningResult& result) {
  const pb::Checkpoint& checkpoint = started.checkpoint;
  const int iteration = started.optimizer->iteration();
  if (Status s = dir.Resume(checkpoint, iteration, history_header,
                            EvaluationsCsvOf(setup).Header());
      !s.ok()) {
    return s;
  }
  if (checkpoint.config_hash() != setup.config_hash) {
    // Resumed with new stop criteria: the directory takes the new config, and the checkpoint
    // says so at once, so that a later --resume DIR without -c continues with it.
    for (StopCriterionChange c : started.changes) {
      c.iteration = iteration;
      spdlog::info("run {}: {} changes from {} to {} at iteration {}", result.run_id, c.field,
                   c.from, c.to, c.iteration);
      result.stop_criteria_changes.push_back(std::move(c));
    }
    if (Status s = dir.WriteConfig(setup.config_text); !s.ok()) return s;
    pb::Checkpoint renewed = checkpoint;
    renewed.set_config_hash(setup.config_hash);
    SetStopCriteriaChanges(result.stop_criteria_changes, &renewed);
    if (Status s = dir.WriteCheckpoint(std::move(renewed)); !s.ok()) return s;
  }
  if (setup.cache) RefillCache(dir.PathOf(results::ResultsDir::kEvaluationsFile), setup, cached);
  spdlog::info("run {}: resuming at iteration {} from {}", result.run_id, iteration,
               dir.PathOf(results::ResultsDir::kCheckpointFile));
  return Status::Ok();
}

// The end of a run (finished, stopped or interrupted): the optimiser's best into the result, the
// final scores when it finished, then pareto.csv (multi-objective), best.json and metrics.json
// with the trajectories. The result's counters and stop reason are the caller's.
Status Conclude(results::ResultsDir& dir, const RunSetup& setup, const RunOptimizer& optimizer,
                bool final_metrics, TuningResult& result) {
  // The iterations' files first: a failed write is reported before the final scores take time.
  if (Status s = dir.Flush(); !s.ok()) return s;
  const OptimizerBest best = optimizer.Best();
  result.best_cost = best.cost;
  result.best_violation = best.violation;
  result.best_position = best.position;
  result.at_bounds = GainsAtBounds(setup, result.best_position);
  result.objective = Label(setup.objectives[0]);
  result.iterations = optimizer.iteration();
  if (const auto front = optimizer.Front()) {
    result.front_size = front->first;
    result.front_lowest_first = front->second;
  }
  const bool finished = result.stop_reason != pso::StopReason::kNone;
  std::optional<FinalScores> scores;
  if (finished && final_metrics && !result.best_position.empty()) {
    scores = FinalizeScores(setup, result);
    // An infeasible best's cost is known once it is scored.
    if (result.best_violation > 0.0) result.best_cost = scores->best.cost();
  }
  results::BestRecord record = MakeBestRecord(result, setup, finished);
  if (Status s = optimizer.Conclude(dir, record); !s.ok()) return s;
  if (Status s = dir.WriteBest(record); !s.ok()) return s;
  if (scores) return WriteFinalMetrics(dir.dir(), setup, *scores);
  return Status::Ok();
}

// The report observers get once at the end (finished = true).
IterationReport FinalReport(const TuningResult& result, const RunSetup& setup, int max_iterations) {
  IterationReport report;
  report.run_id = result.run_id;
  report.iteration = result.iterations;
  report.max_iterations = max_iterations;
  report.best_cost = result.best_cost;
  report.cost_label = result.CostLabel();
  report.best_position = result.best_position;
  report.names = &setup.names;
  SetCounters(report, setup, result.evaluations, result.cache_hits);
  report.elapsed_s = result.elapsed_s;
  report.finished = true;
  return report;
}

// Trajectories (~6 MB), evaluations.csv (~100 B per evaluation) and checkpoints: 64 MiB covers
// long runs; less is refused before any work is done.
constexpr uint64_t kMinFreeBytes = 64ull << 20;

// A result as the run starts it: the run's id, gain names, seed and evaluator.
TuningResult NewResult(const RunSetup& setup, const std::string& evaluator,
                       const TuningRunOptions& options) {
  TuningResult result;
  result.run_id = options.run_id;
  result.names = setup.names;
  result.seed = setup.multi_objective() ? setup.mopso.seed : setup.swarm.seed;
  result.evaluator = evaluator + (setup.multi_objective() ? ", multi-objective" : "");
  return result;
}

}  // namespace

Expected<pb::Checkpoint> CheckCheckpointFile(std::string_view file, const std::string& path,
                                             const RunSetup& setup) {
  auto restored = RestoreCheckpointFile(file, path, setup);
  if (!restored.ok()) return restored.status();
  return std::move(restored->checkpoint);
}

Expected<pb::Checkpoint> LoadCheckpoint(const std::string& dir, const RunSetup& setup) {
  auto restored = RestoreCheckpoint(dir, setup);
  if (!restored.ok()) return restored.status();
  return std::move(restored->checkpoint);
}

const char* RunResultsFileIn(const std::string& dir) {
  std::error_code error;
  for (const char* file : {"checkpoint.textproto", "checkpoint.pb", "history.csv",
                           "evaluations.csv", "best.json"}) {
    if (std::filesystem::exists(std::filesystem::path(dir) / file, error)) return file;
  }
  return nullptr;
}

std::string NewRunId() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  std::random_device device;
  char suffix[8];
  std::snprintf(suffix, sizeof suffix, "%04x", device() & 0xffffu);
  return std::string(stamp) + "-" + suffix;
}

Expected<TuningResult> RunTuning(const RunSetup& setup, Evaluator& inner,
                                 const TuningRunOptions& options, RunObserver* observer) {
  // One writer per results directory, for the whole run (a second run or --resume is refused).
  auto dir = results::ResultsDir::Lock(options.output_dir, kMinFreeBytes);
  if (!dir.ok()) return dir.status();
  auto started = StartRun(dir->dir(), setup, options.resume);
  if (!started.ok()) return started.status();
  RunOptimizer& optimizer = *started->optimizer;

  CachingEvaluator cached(inner);
  Evaluator& evaluator = setup.cache ? static_cast<Evaluator&>(cached) : inner;
  TuningResult result = NewResult(setup, evaluator.Describe(), options);
  RunCounters counters;
  const results::HistoryCsv history = optimizer.History();
  const results::EvaluationsCsv evaluations_layout = EvaluationsCsvOf(setup);
  if (options.resume) {
    if (Status s = ContinueFromCheckpoint(dir->dir(), *started, result, counters); !s.ok()) return s;
    if (Status s = ResumeResults(*dir, setup, *started, history.Header(), cached, result); !s.ok()) {
      return s;
    }
  } else if (Status s = dir->StartFresh(setup.config_text, history.Header(),
                                        evaluations_layout.Header());
             !s.ok()) {
    return s;
  }

  const auto start = Clock::now();
  auto elapsed = [&] {
    return counters.elapsed_before + std::chrono::duration<double>(Clock::now() - start).count();
  };
  // (After a resume the refilled cache answers what the interrupted run had simulated, so the
  // counts continue as if the run had never stopped.)
  auto cache_hits = [&] { return counters.hits_before + (setup.cache ? cached.hits() : 0); };
  int64_t& evaluations = counters.evaluations;
  int64_t evaluations_this_session = 0;
  SimulationRate rate;

  for (;;) {
    result.stop_reason = optimizer.CheckStop(elapsed());
    if (result.stop_reason != pso::StopReason::kNone) break;
    if (options.stop_requested != nullptr && options.stop_requested->load()) {
      result.stop_detail = "interrupted";
      break;
    }
    const std::vector<std::vector<double>> candidates = optimizer.Ask();
    // Exact pruning (docs/pruning.md): each candidate may stop at the cost where it cannot matter.
    const std::vector<double> bounds = setup.prune ? optimizer.PruneBounds() : std::vector<double>{};
    auto scored = ScoreCandidates(setup, evaluator, candidates, bounds);
    if (!scored.ok()) return scored.status();
    const int iteration = optimizer.iteration() + 1;  // 1-based: the generation being told
    std::string rows;
    for (size_t i = 0; i < candidates.size(); ++i) {
      const ScoredCandidate& c = (*scored)[i];
      result.rhs_evaluations += c.rhs_evaluations;
      result.episodes_pruned += c.episodes_pruned;
      if (c.status == sim::EpisodeStatus::kPruned && setup.cache && setup.scenarios.size() > 1) {
        // evaluations.csv keeps one status per row: a resume refills every case of a pruned row
        // as pruned, and so does the live cache (the same entries either way).
        for (size_t s = 0; s < setup.scenarios.size(); ++s) {
          cached.MarkPruned({candidates[i], static_cast<int>(s)});
        }
      }
      evaluations_layout.AppendRow(rows, EvaluationRowOf(iteration, i, candidates[i], c));
    }
    const IterationSummary summary = optimizer.Tell(*scored);
    evaluations += static_cast<int64_t>(candidates.size());
    evaluations_this_session += static_cast<int64_t>(candidates.size());
    const double now = elapsed();
    std::string history_row;
    history.AppendRow(history_row,
                      {iteration, summary.best_cost, summary.mean_cost, evaluations, cache_hits(),
                       summary.island_best_costs, now, summary.front_size});
    if (Status s = dir->AppendIteration(
            std::move(rows), std::move(history_row),
            MakeCheckpoint(result, setup, optimizer, evaluations, cache_hits(), now));
        !s.ok()) {
      return s;
    }
    if (Status s = CheckTheSearchCanLearn(setup, iteration, *scored); !s.ok()) return s;
    if (observer != nullptr) {
      IterationReport report;
      report.run_id = result.run_id;
      report.iteration = optimizer.iteration();
      report.max_iterations = optimizer.max_iterations();
      report.best_cost = summary.best_cost_now;
      report.cost_label = optimizer.BestCostLabel();
      report.mean_cost = summary.mean_cost;
      report.best_position = summary.best_position;
      report.names = &setup.names;
      SetCounters(report, setup, evaluations, cache_hits());
      report.elapsed_s = now;
      const double session_time = now - counters.elapsed_before;
      report.evaluations_per_s =
          session_time > 0 ? static_cast<double>(evaluations_this_session) / session_time : 0.0;
      const int64_t simulated_this_session =
          evaluations_this_session * static_cast<int64_t>(setup.scenarios.size()) -
          (cache_hits() - counters.hits_before);
      report.simulated_per_s = rate.Update(counters.elapsed_before, now, simulated_this_session);
      observer->OnIteration(report);
    }
  }

  result.evaluations = evaluations;
  result.cache_hits = cache_hits();
  result.episodes = result.evaluations * static_cast<int64_t>(setup.scenarios.size());
  result.elapsed_s = elapsed();
  if (Status s = Conclude(*dir, setup, optimizer, options.final_metrics, result); !s.ok()) return s;
  if (observer != nullptr) {
    observer->OnIteration(FinalReport(result, setup, optimizer.max_iterations()));
  }
  return result;
}

Expected<TuningResult> ConcludeInterruptedRun(const RunSetup& setup, Evaluator& evaluator,
                                              const TuningRunOptions& options) {
  auto dir = results::ResultsDir::Lock(options.output_dir, 0);
  if (!dir.ok()) return dir.status();
  auto started = StartRun(dir->dir(), setup, true);
  if (!started.ok()) return started.status();
  // Described as RunTuning describes it (with the cache in front when the config has it).
  const std::string described =
      setup.cache ? CachingEvaluator(evaluator).Describe() : evaluator.Describe();
  TuningResult result = NewResult(setup, described, options);
  RunCounters counters;
  if (Status s = ContinueFromCheckpoint(dir->dir(), *started, result, counters); !s.ok()) return s;
  result.stop_detail = "interrupted";
  result.evaluations = counters.evaluations;
  result.cache_hits = counters.hits_before;
  result.episodes = result.evaluations * static_cast<int64_t>(setup.scenarios.size());
  result.elapsed_s = counters.elapsed_before;
  if (Status s = Conclude(*dir, setup, *started->optimizer, false, result); !s.ok()) return s;
  return result;
}

}  // namespace dptune
