#include "coordinator/tuning_run.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <limits>
#include <map>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <nlohmann/json.hpp>

#include "checkpoint.pb.h"
#include "common/files.hpp"
#include "common/hash.hpp"
#include "common/logging.hpp"
#include "coordinator/caching_evaluator.hpp"
#include "coordinator/checkpoint_file.hpp"
#include "coordinator/pso/swarm_state_proto.hpp"
#include "coordinator/results/best_record.hpp"
#include "coordinator/results/pareto_csv.hpp"
#include "coordinator/scoring.hpp"
#include "worker/episode_summary.hpp"
#include "worker/sim/gains.hpp"

namespace dptune {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string Exact(double v) { return ExactNumber(v); }

// A swarm cost as outputs show a cost: an infeasible candidate's (kInfeasibleCost and above) as
// +inf, "no feasible candidate" (its violation is shown apart).
double FeasibleCost(double swarm_cost) { return IsInfeasibleCost(swarm_cost) ? kInfinity : swarm_cost; }

// The length and FNV-1a of a CSV's bytes so far. The run's thread keeps it as it hands rows to
// the writer, and each checkpoint records it (Checkpoint.history_csv / evaluations_csv), so that
// a resume can prove the files are the ones the run wrote up to that checkpoint.
struct CsvDigest {
  uint64_t bytes = 0;
  uint64_t hash = kFnv1a64Offset;
  void Add(std::string_view text) {
    bytes += text.size();
    hash = Fnv1a64(text, hash);
  }
  void ToProto(pb::CsvDigest* out) const {
    out->set_bytes(bytes);
    out->set_fnv1a64(hash);
  }
};

// Appends rows to a CSV file; the header is written when the file is new. Open and digest()
// belong to the run's thread, Write to the background writer's: Account(rows) on the run's
// thread, then Write(rows) on the writer's, keeps the digest equal to the file once written.
class CsvAppender {
 public:
  /// `start`: the digest of the file as it is (a resumed run's, checked); ignored when fresh.
  Status Open(const std::string& path, const std::string& header, bool append,
              const CsvDigest& start = {}) {
    const bool fresh = !append || !fs::exists(path);
    out_.open(path, fresh ? std::ios::trunc : std::ios::app);
    if (!out_) return IoError(path + ": cannot open for writing");
    digest_ = fresh ? CsvDigest{} : start;
    if (fresh) {
      out_ << header << '\n';
      digest_.Add(header + '\n');
    }
    path_ = path;
    return Status::Ok();
  }
  void Account(std::string_view rows) { digest_.Add(rows); }
  const CsvDigest& digest() const { return digest_; }
  Status Write(const std::string& rows) {
    out_ << rows;
    out_.flush();
    if (!out_) return IoError(path_ + ": write failed (disk full?)");
    return Status::Ok();
  }

 private:
  std::ofstream out_;
  std::string path_;
  CsvDigest digest_;
};

// What a resumed run keeps of one CSV: its first bytes, those the checkpoint vouches for.
struct KeptCsv {
  std::string path;
  std::string kept;        ///< the file's bytes up to the checkpoint's iteration
  uint64_t file_bytes = 0;  ///< the file's length now

  CsvDigest digest() const {
    CsvDigest d;
    d.Add(kept);
    return d;
  }
  /// Drops what follows `kept` (rows of an iteration after the checkpoint, perhaps torn).
  Status Apply(int last_iteration) const {
    if (kept.size() == file_bytes) return Status::Ok();
    spdlog::info("{}: {} bytes after the checkpoint's iteration {} dropped (they are redone)",
                 path, file_bytes - kept.size(), last_iteration);
    return WriteFileAtomically(path, kept);
  }
};

// Checks a resumed run's CSV against its checkpoint; refuses (exit 2) what cannot agree. With
// the checkpoint's digest (every checkpoint since 2026-12-17) the file's first `bytes` must hash
// to it, so a missing, shorter or different file (cut, edited, or copied in from another run)
// is refused: its lost rows cannot be rebuilt from the checkpoint. Without one (an older
// checkpoint) the first line must be `header`; rows after `last_iteration` or torn are dropped.
Expected<KeptCsv> CheckCsv(const std::string& path, const std::string& header,
                           const pb::CsvDigest* recorded, int last_iteration) {
  const std::string iteration = std::to_string(last_iteration);
  auto text = ReadFile(path);
  if (!text.ok()) {
    return InvalidArgument(path + ": missing, but the checkpoint of iteration " + iteration +
                           " continues it; restore the file or start a new run");
  }
  KeptCsv result{path, std::string(), text->size()};
  if (recorded != nullptr) {
    const uint64_t bytes = recorded->bytes();
    const auto refuse = [&](const std::string& what) {
      return InvalidArgument(path + ": " + what + " the checkpoint of iteration " + iteration +
                             " recorded (" + std::to_string(bytes) + " bytes, fnv1a64 " +
                             std::to_string(recorded->fnv1a64()) +
                             "): it was cut, edited or copied from another run; restore it or "
                             "start a new run");
    };
    if (text->size() < bytes) {
      return refuse("has " + std::to_string(text->size()) + " bytes, fewer than");
    }
    result.kept = text->substr(0, bytes);
    if (Fnv1a64(result.kept) != recorded->fnv1a64()) {
      return refuse("its first " + std::to_string(bytes) + " bytes differ from those");
    }
    return result;
  }
  if (text->compare(0, header.size() + 1, header + '\n') != 0) {
    return InvalidArgument(path + ": its first line is not this run's header (" + header +
                           "); restore the file or start a new run");
  }
  for (size_t start = 0; start < text->size();) {
    const size_t end = text->find('\n', start);
    if (end == std::string::npos) break;  // a torn last line is dropped
    const std::string_view line(text->data() + start, end - start + 1);
    if (start == 0 || std::atoi(line.data()) <= last_iteration) result.kept += line;
    start = end + 1;
  }
  return result;
}

// "ISE", "EFFORT": an objective as the config spells it.
std::string ObjectiveLabel(Objective objective) {
  std::string name(ToString(objective));
  for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return name;
}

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

// The swarm state of a checkpoint, by kind: `swarm` for a single-objective run, `mopso` for a
// multi-objective one.
void SetSwarmState(const pso::Islands& islands, pb::Checkpoint* checkpoint) {
  pso::ToProto(islands.island(0).State(), checkpoint->mutable_swarm());
  for (int j = 1; j < islands.count(); ++j) {
    pso::ToProto(islands.island(j).State(), checkpoint->add_more_islands());
  }
}
void SetSwarmState(const pso::MultiObjectiveSwarm& swarm, pb::Checkpoint* checkpoint) {
  pso::ToProto(swarm.State(), checkpoint->mutable_mopso());
}

// Doubles as the shortest text that reads back exactly (AppendExactNumber) instead of protobuf's
// %.17g: the checkpoint of a 2000-particle swarm, written after every iteration, took most of a
// zero-cost-episode run's time in printf.
class ShortestDoublePrinter final : public google::protobuf::TextFormat::FastFieldValuePrinter {
 public:
  void PrintDouble(double value,
                   google::protobuf::TextFormat::BaseTextGenerator* generator) const override {
    std::string text;
    AppendExactNumber(text, value);
    generator->PrintString(text);
  }
};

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

template <typename SwarmT>
pb::Checkpoint MakeCheckpoint(const TuningResult& result, const RunSetup& setup,
                              const SwarmT& swarm, int64_t evaluations, int64_t cache_hits,
                              double elapsed_s) {
  pb::Checkpoint checkpoint;
  SetStopCriteriaChanges(result.stop_criteria_changes, &checkpoint);
  checkpoint.set_run_id(result.run_id);
  checkpoint.set_rhs_evaluations(result.rhs_evaluations);
  checkpoint.set_episodes_pruned(result.episodes_pruned);
  checkpoint.set_config_hash(setup.config_hash);
  checkpoint.set_seed(setup.multi_objective() ? setup.mopso.seed : setup.swarm.seed);
  SetSwarmState(swarm, &checkpoint);
  checkpoint.set_evaluations(evaluations);
  checkpoint.set_cache_hits(cache_hits);
  checkpoint.set_elapsed_s(elapsed_s);
  checkpoint.set_written_by("dptune 0.1.0");
  checkpoint.set_format(kCheckpointFormat);
  return checkpoint;
}

Status WriteCheckpoint(const std::string& path, const pb::Checkpoint& checkpoint) {
  std::string text;
  google::protobuf::TextFormat::Printer printer;
  printer.SetDefaultFieldValuePrinter(new ShortestDoublePrinter());
  if (!printer.PrintToString(checkpoint, &text)) return Internal("cannot print checkpoint");
  return WriteFileAtomically(path, SealCheckpoint(std::move(text)));
}

// The files of one iteration, written by the background writer in this order (a crash leaves
// rows of at most one iteration beyond the checkpoint, which a resume drops): evaluations.csv
// rows, the history.csv row, the checkpoint.
// The checkpoint records both CSVs' digests with these rows counted.
Status SubmitIteration(BackgroundWriter& writer, CsvAppender& evaluations_csv,
                       CsvAppender& history, std::string rows, std::string history_row,
                       const std::string& checkpoint_path, pb::Checkpoint checkpoint) {
  evaluations_csv.Account(rows);
  history.Account(history_row);
  evaluations_csv.digest().ToProto(checkpoint.mutable_evaluations_csv());
  history.digest().ToProto(checkpoint.mutable_history_csv());
  if (Status s = writer.Submit([&evaluations_csv, rows = std::move(rows)] {
        return evaluations_csv.Write(rows);
      });
      !s.ok()) {
    return s;
  }
  if (Status s = writer.Submit([&history, row = std::move(history_row)] { return history.Write(row); });
      !s.ok()) {
    return s;
  }
  return writer.Submit([&checkpoint_path, checkpoint = std::move(checkpoint)] {
    return WriteCheckpoint(checkpoint_path, checkpoint);
  });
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
      CandidateEvaluation e;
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
      CandidateEvaluation e;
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
  Scoring scoring{setup.scenarios, setup.objectives, setup.aggregation};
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
  const Scoring scoring{setup.scenarios, setup.objectives, setup.aggregation};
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

// The swarm a run starts from: `swarm` for a single-objective run, `mopso` for a multi-objective
// one (exactly one is set), and after a resume the checkpoint it was restored from.
struct StartingSwarm {
  pb::Checkpoint checkpoint;
  /// What this resume changes in the stop criteria (the checkpoint's config differs from the
  /// run's in these only); empty for the run's own config.
  std::vector<StopCriterionChange> changes;
  std::optional<pso::Islands> swarm;  // optimizer.islands swarms (one unless it says more)
  std::optional<pso::MultiObjectiveSwarm> mopso;

  int iteration() const { return swarm ? swarm->iteration() : mopso->iteration(); }
};

std::string RunKind(bool multi_objective) {
  return multi_objective ? "multi-objective (MOPSO, cost.objectives)" : "single-objective (PSO)";
}

// A restore's refusal as InvalidArgument (exit 2) naming the checkpoint file.
Status RefusedIn(const std::string& path, const Status& status) {
  return InvalidArgument(status.WithContext(path).message());
}

// The checkpoint of DIR, checked whole (before a coordinator publishes anything on DDS): it
// parses, it is complete (it has a swarm state and written_by, and its evaluation count agrees
// with its iterations), it is of this run's kind (single- or multi-objective), it belongs to this
// config, and the swarm restores. Otherwise InvalidArgument (exit 2) naming the file and what is
// wrong: a refused checkpoint is never half-used.
Expected<StartingSwarm> RestoreCheckpointFile(std::string_view file, const std::string& path,
                                           const RunSetup& setup) {
  // The seal first: a changed digit parses, but it does not hash the same.
  auto text = UnsealCheckpoint(file, path);
  if (!text.ok()) return text.status();
  StartingSwarm restored;
  pb::Checkpoint& checkpoint = restored.checkpoint;
  google::protobuf::TextFormat::Parser parser;
  class Silent : public google::protobuf::io::ErrorCollector {
   public:
    void AddError(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  } silent;
  parser.RecordErrorsTo(&silent);
  if (!parser.ParseFromString(std::string(*text), &checkpoint) ||
      checkpoint.state_case() == pb::Checkpoint::STATE_NOT_SET || checkpoint.written_by().empty()) {
    return InvalidArgument(path + ": corrupt or truncated checkpoint (not a complete "
                           "dptune.pb.Checkpoint); refusing to resume from it");
  }
  if (checkpoint.format() != kCheckpointFormat) {
    return InvalidArgument(path + ": checkpoint of format " + std::to_string(checkpoint.format()) +
                           " (this dptune reads " + std::to_string(kCheckpointFormat) +
                           "); refusing to resume from it");
  }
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
  int swarm_size = 0;
  if (multi_objective) {
    auto state = pso::FromProto(checkpoint.mopso());
    if (!state.ok()) return RefusedIn(path, state.status());
    auto swarm = pso::MultiObjectiveSwarm::Restore(
        setup.bounds, setup.mopso, static_cast<int>(setup.objectives.size()), *state);
    if (!swarm.ok()) return RefusedIn(path, swarm.status());
    restored.mopso.emplace(std::move(*swarm));
    swarm_size = setup.mopso.swarm_size;
  } else {
    std::vector<pso::SwarmState> states;
    auto state = pso::FromProto(checkpoint.swarm());
    if (!state.ok()) return RefusedIn(path, state.status());
    states.push_back(std::move(*state));
    for (const pb::SwarmState& island : checkpoint.more_islands()) {
      auto more = pso::FromProto(island);
      if (!more.ok()) return RefusedIn(path, more.status());
      states.push_back(std::move(*more));
    }
    auto swarm = pso::Islands::Restore(setup.bounds, setup.swarm, setup.islands, states);
    if (!swarm.ok()) return RefusedIn(path, swarm.status());
    restored.swarm.emplace(std::move(*swarm));
    swarm_size = setup.swarm.swarm_size * setup.islands.islands;
  }
  const int64_t expected = static_cast<int64_t>(restored.iteration()) * swarm_size;
  if (checkpoint.evaluations() != expected) {
    return InvalidArgument(path + ": corrupt checkpoint: " +
                           std::to_string(checkpoint.evaluations()) + " evaluations after " +
                           std::to_string(restored.iteration()) + " iterations of " +
                           std::to_string(swarm_size) + " particles; refusing to "
                           "resume from it");
  }
  return restored;
}

Expected<StartingSwarm> RestoreCheckpoint(const std::string& dir, const RunSetup& setup) {
  const std::string path = (std::filesystem::path(dir) / "checkpoint.pb").string();
  auto file = ReadFile(path);
  if (!file.ok()) return InvalidArgument(path + ": no checkpoint to resume from");
  return RestoreCheckpointFile(*file, path, setup);
}

// The counters a run continues from: zero for a fresh run, the checkpoint's after a resume.
struct RunCounters {
  int64_t evaluations = 0;
  int64_t hits_before = 0;
  double elapsed_before = 0.0;
};

// The swarm a run starts from: DIR's checkpoint restored (resume), or a new one of the config's
// kind (its checkpoint member left empty).
Expected<StartingSwarm> StartSwarm(const fs::path& dir, const RunSetup& setup, bool resume) {
  if (resume) return RestoreCheckpoint(dir.string(), setup);
  StartingSwarm fresh;
  if (setup.multi_objective()) {
    auto created = pso::MultiObjectiveSwarm::Create(setup.bounds, setup.mopso,
                                                    static_cast<int>(setup.objectives.size()));
    if (!created.ok()) return created.status().WithContext(setup.source);
    fresh.mopso.emplace(std::move(*created));
  } else {
    auto created = pso::Islands::Create(setup.bounds, setup.swarm, setup.islands);
    if (!created.ok()) return created.status().WithContext(setup.source);
    fresh.swarm.emplace(std::move(*created));
  }
  return fresh;
}

// DIR/config.textproto: the run's config as loaded (seed applied), what --resume DIR reads.
Status WriteRunConfig(const fs::path& dir, const RunSetup& setup) {
  std::string config_text;
  google::protobuf::TextFormat::PrintToString(setup.config, &config_text);
  return WriteFileAtomically((dir / "config.textproto").string(), config_text);
}

// Starts the results files of a fresh run (config.textproto, both CSVs with their headers), or
// continues those of a resumed one from `started`: the checkpoint's run id and counters, both
// CSVs checked against the checkpoint (CheckCsv) and cut back to it, the cache refilled, both
// opened for appending. `history_header`: history.csv's first line.
Status StartResultsFiles(const fs::path& dir, const RunSetup& setup, const StartingSwarm& started,
                         bool resume, const std::string& history_header, CachingEvaluator& cached,
                         TuningResult& result, RunCounters& counters, CsvAppender& history,
                         CsvAppender& evaluations_csv) {
  if (resume) {
    const pb::Checkpoint& checkpoint = started.checkpoint;
    if (!result.run_id.empty() && !checkpoint.run_id().empty() &&
        result.run_id != checkpoint.run_id()) {
      return InvalidArgument("--run-id " + result.run_id + ": " + (dir / "checkpoint.pb").string() +
                             " is of run " + checkpoint.run_id() +
                             " (a resumed run keeps its id; leave --run-id out)");
    }
    if (!checkpoint.run_id().empty()) result.run_id = checkpoint.run_id();
    counters.evaluations = checkpoint.evaluations();
    counters.hits_before = checkpoint.cache_hits();
    counters.elapsed_before = checkpoint.elapsed_s();
    result.rhs_evaluations = checkpoint.rhs_evaluations();
    result.episodes_pruned = checkpoint.episodes_pruned();
    // Both files are checked before either is changed: a refused resume leaves DIR as it was.
    const std::string history_path = (dir / "history.csv").string();
    const std::string evaluations_path = (dir / "evaluations.csv").string();
    auto history_kept = CheckCsv(
        history_path, history_header,
        checkpoint.has_history_csv() ? &checkpoint.history_csv() : nullptr, started.iteration());
    if (!history_kept.ok()) return history_kept.status();
    auto evaluations_kept = CheckCsv(
        evaluations_path, EvaluationsCsvOf(setup).Header(),
        checkpoint.has_evaluations_csv() ? &checkpoint.evaluations_csv() : nullptr,
        started.iteration());
    if (!evaluations_kept.ok()) return evaluations_kept.status();
    for (const auto* kept : {&*history_kept, &*evaluations_kept}) {
      if (Status s = kept->Apply(started.iteration()); !s.ok()) return s;
    }
    for (const pb::StopCriterionChange& c : checkpoint.stop_criteria_changes()) {
      result.stop_criteria_changes.push_back({c.iteration(), c.field(), c.from(), c.to()});
    }
    if (checkpoint.config_hash() != setup.config_hash) {
      // Resumed with new stop criteria: the directory takes the new config, and the checkpoint
      // says so at once, so that a later --resume DIR without -c continues with it.
      for (StopCriterionChange c : started.changes) {
        c.iteration = started.iteration();
        spdlog::info("run {}: {} changes from {} to {} at iteration {}", result.run_id, c.field,
                     c.from, c.to, c.iteration);
        result.stop_criteria_changes.push_back(std::move(c));
      }
      if (Status s = WriteRunConfig(dir, setup); !s.ok()) return s;
      pb::Checkpoint renewed = checkpoint;
      renewed.set_config_hash(setup.config_hash);
      SetStopCriteriaChanges(result.stop_criteria_changes, &renewed);
      if (Status s = WriteCheckpoint((dir / "checkpoint.pb").string(), renewed); !s.ok()) return s;
    }
    // The cache is refilled from rows the checkpoint vouches for.
    if (setup.cache) RefillCache(evaluations_path, setup, cached);
    spdlog::info("run {}: resuming at iteration {} from {}", result.run_id, started.iteration(),
                 (dir / "checkpoint.pb").string());
    if (Status s = history.Open(history_path, history_header, true, history_kept->digest());
        !s.ok()) {
      return s;
    }
    return evaluations_csv.Open(evaluations_path, EvaluationsCsvOf(setup).Header(), true,
                                evaluations_kept->digest());
  }
  if (Status s = WriteRunConfig(dir, setup); !s.ok()) return s;
  if (Status s = history.Open((dir / "history.csv").string(), history_header, false); !s.ok()) {
    return s;
  }
  return evaluations_csv.Open((dir / "evaluations.csv").string(), EvaluationsCsvOf(setup).Header(),
                              false);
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
  for (const char* file : {"checkpoint.pb", "history.csv", "evaluations.csv", "best.json"}) {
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

namespace {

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

// The multi-objective run (cost.objectives lists two or more): MOPSO with a Pareto archive.
// Writes pareto.csv (the front, sorted by the first objective) and picks the member with equal
// normalised weights as best.json's gains. Checkpoints (Checkpoint.mopso) after every iteration
// and resumes bit for bit, as the single-objective run.
Expected<TuningResult> RunParetoTuning(const RunSetup& setup, Evaluator& inner,
                                       const TuningRunOptions& options, RunObserver* observer) {
  const fs::path dir(options.output_dir);
  const results::EvaluationsCsv evaluations_layout = EvaluationsCsvOf(setup);
  const std::string checkpoint_path = (dir / "checkpoint.pb").string();
  TuningResult result;
  result.run_id = options.run_id;
  result.names = setup.names;
  result.seed = setup.mopso.seed;
  CachingEvaluator cached(inner);
  Evaluator& evaluator = setup.cache ? static_cast<Evaluator&>(cached) : inner;
  result.evaluator = evaluator.Describe() + ", multi-objective";

  auto started = StartSwarm(dir, setup, options.resume);
  if (!started.ok()) return started.status();
  pso::MultiObjectiveSwarm& swarm = *started->mopso;
  RunCounters counters;
  CsvAppender history, evaluations_csv;
  if (Status s = StartResultsFiles(
          dir, setup, *started, options.resume,
          "iteration,best_cost,mean_cost,evaluations,cache_hits,elapsed_s,front_size", cached,
          result, counters, history, evaluations_csv);
      !s.ok()) {
    return s;
  }
  // Declared after the files it writes: destroyed (and so finished) first.
  BackgroundWriter writer;
  const auto start = Clock::now();
  auto elapsed = [&] {
    return counters.elapsed_before + std::chrono::duration<double>(Clock::now() - start).count();
  };
  auto cache_hits = [&] { return counters.hits_before + (setup.cache ? cached.hits() : 0); };
  int64_t& evaluations = counters.evaluations;
  int64_t evaluations_this_session = 0;
  SimulationRate rate;
  while (!swarm.Done()) {
    if (options.stop_requested != nullptr && options.stop_requested->load()) {
      result.stop_detail = "interrupted";
      break;
    }
    const std::vector<std::vector<double>> candidates = swarm.Ask();
    auto scored = ScoreCandidates(setup, evaluator, candidates);
    if (!scored.ok()) return scored.status();
    const int iteration = swarm.iteration() + 1;
    std::vector<std::vector<double>> objectives;
    std::string rows;
    double sum = 0.0;
    int finite = 0;
    for (size_t i = 0; i < candidates.size(); ++i) {
      objectives.push_back((*scored)[i].objectives);
      result.rhs_evaluations += (*scored)[i].rhs_evaluations;
      evaluations_layout.AppendRow(rows,
                                   EvaluationRowOf(iteration, i, candidates[i], (*scored)[i]));
      if (std::isfinite((*scored)[i].objectives[0])) {
        sum += (*scored)[i].objectives[0];
        ++finite;
      }
    }
    swarm.Tell(objectives);
    evaluations += static_cast<int64_t>(candidates.size());
    evaluations_this_session += static_cast<int64_t>(candidates.size());
    double best_first = std::numeric_limits<double>::infinity();
    for (const pso::ParetoPoint& p : swarm.archive().points()) {
      best_first = std::min(best_first, p.objectives[0]);
    }
    const double mean = finite > 0 ? sum / finite : std::numeric_limits<double>::quiet_NaN();
    const double now = elapsed();
    if (Status s = SubmitIteration(
            writer, evaluations_csv, history, std::move(rows),
            std::to_string(iteration) + "," + Exact(best_first) + "," + Exact(mean) + "," +
                std::to_string(evaluations) + "," + std::to_string(cache_hits()) + "," +
                Exact(now) + "," + std::to_string(swarm.archive().points().size()) + "\n",
            checkpoint_path,
            MakeCheckpoint(result, setup, swarm, evaluations, cache_hits(), now));
        !s.ok()) {
      return s;
    }
    if (Status s = CheckTheSearchCanLearn(setup, iteration, *scored); !s.ok()) return s;
    if (observer != nullptr) {
      IterationReport report;
      report.run_id = result.run_id;
      report.iteration = swarm.iteration();
      report.max_iterations = setup.mopso.max_iterations;
      report.best_cost = best_first;
      report.cost_label = "front's lowest " + ObjectiveLabel(setup.objectives[0]);
      report.mean_cost = mean;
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
  if (Status s = writer.Flush(); !s.ok()) return s;
  result.iterations = swarm.iteration();
  result.evaluations = evaluations;
  result.cache_hits = cache_hits();
  result.episodes = result.evaluations * static_cast<int64_t>(setup.scenarios.size());
  result.elapsed_s = elapsed();
  result.stop_reason = swarm.Done() ? pso::StopReason::kMaxIterations : pso::StopReason::kNone;

  // The front, sorted by the first objective.
  std::vector<pso::ParetoPoint> front = swarm.archive().points();
  std::sort(front.begin(), front.end(), [](const auto& a, const auto& b) {
    return a.objectives[0] < b.objectives[0];
  });
  results::ParetoFront pareto{setup.names, {}, {}};
  for (Objective o : setup.objectives) pareto.objective_names.emplace_back(ToString(o));
  for (const pso::ParetoPoint& p : front) pareto.members.push_back({p.position, p.objectives});
  if (Status s = WriteFileAtomically((dir / "pareto.csv").string(), results::ParetoCsvText(pareto));
      !s.ok()) {
    return s;
  }

  const bool finished = result.stop_reason != pso::StopReason::kNone;
  std::vector<double> weights(setup.objectives.size(), 1.0 / setup.objectives.size());
  if (!swarm.archive().empty()) {
    const pso::ParetoPoint& pick = swarm.archive().PickByWeights(weights);
    result.best_position = pick.position;
    result.best_cost = pick.objectives[0];
  } else {
    result.best_cost = std::numeric_limits<double>::infinity();
  }
  result.at_bounds = GainsAtBounds(setup, result.best_position);
  result.objective = ObjectiveLabel(setup.objectives[0]);
  result.front_size = static_cast<int>(front.size());
  result.front_lowest_first = std::numeric_limits<double>::infinity();
  for (const pso::ParetoPoint& p : front) {
    result.front_lowest_first = std::min(result.front_lowest_first, p.objectives[0]);
  }
  std::optional<FinalScores> scores;
  if (finished && options.final_metrics && !result.best_position.empty()) {
    scores = FinalizeScores(setup, result);
  }
  results::BestRecord best = MakeBestRecord(result, setup, finished);
  best.pareto_size = static_cast<int64_t>(front.size());
  best.pick_weights = weights;
  if (Status s = results::WriteBestRecord((dir / "best.json").string(), best); !s.ok()) return s;
  if (scores) {
    if (Status s = WriteFinalMetrics(dir, setup, *scores); !s.ok()) return s;
  }
  if (observer != nullptr) observer->OnIteration(FinalReport(result, setup, setup.mopso.max_iterations));
  return result;
}

}  // namespace

Expected<TuningResult> RunTuning(const RunSetup& setup, Evaluator& inner,
                                 const TuningRunOptions& options, RunObserver* observer) {
  const fs::path dir(options.output_dir);
  const results::EvaluationsCsv evaluations_layout = EvaluationsCsvOf(setup);
  // Trajectories (~6 MB), evaluations.csv (~100 B per evaluation) and checkpoints: 64 MiB covers
  // long runs; less is refused before any work is done.
  constexpr uint64_t kMinFreeBytes = 64ull << 20;
  if (Status s = EnsureWritableDirectory(dir.string(), kMinFreeBytes); !s.ok()) return s;
  // One writer per results directory, for the whole run (a second run or --resume is refused).
  auto lock = DirectoryLock::Acquire(dir.string());
  if (!lock.ok()) return lock.status();
  const DirectoryLock held = std::move(*lock);
  if (setup.multi_objective()) return RunParetoTuning(setup, inner, options, observer);
  const std::string checkpoint_path = (dir / "checkpoint.pb").string();

  TuningResult result;
  result.run_id = options.run_id;
  result.names = setup.names;
  result.seed = setup.swarm.seed;

  CachingEvaluator cached(inner);
  Evaluator& evaluator = setup.cache ? static_cast<Evaluator&>(cached) : inner;
  result.evaluator = evaluator.Describe();

  auto started = StartSwarm(dir, setup, options.resume);
  if (!started.ok()) return started.status();
  std::optional<pso::Islands>& swarm = started->swarm;
  RunCounters counters;
  CsvAppender history, evaluations_csv;
  // With islands, each island's best after the iteration (its migrants included) before elapsed_s.
  std::string history_header = "iteration,best_cost,mean_cost,evaluations,cache_hits";
  if (swarm->count() > 1) {
    for (int j = 0; j < swarm->count(); ++j) {
      history_header += ",island" + std::to_string(j) + "_best_cost";
    }
  }
  history_header += ",elapsed_s";
  if (Status s = StartResultsFiles(dir, setup, *started, options.resume, history_header,
                                   cached, result, counters, history, evaluations_csv);
      !s.ok()) {
    return s;
  }
  // Declared after the files it writes: destroyed (and so finished) first.
  BackgroundWriter writer;

  const auto start = Clock::now();
  auto elapsed = [&] {
    return counters.elapsed_before + std::chrono::duration<double>(Clock::now() - start).count();
  };
  auto cache_hits = [&] { return counters.hits_before + (setup.cache ? cached.hits() : 0); };
  // (After a resume the refilled cache answers what the interrupted run had simulated, so the
  // counts continue as if the run had never stopped.)
  int64_t& evaluations = counters.evaluations;
  int64_t evaluations_this_session = 0;
  SimulationRate rate;

  for (;;) {
    result.stop_reason = swarm->CheckStop(elapsed());
    if (result.stop_reason != pso::StopReason::kNone) break;
    if (options.stop_requested != nullptr && options.stop_requested->load()) {
      result.stop_detail = "interrupted";
      break;
    }
    const std::vector<std::vector<double>> candidates = swarm->Ask();
    // Exact pruning: a candidate only matters if it beats its particle's personal best.
    const std::vector<double> bounds = setup.prune ? swarm->PersonalBestCosts() : std::vector<double>{};
    auto scored = ScoreCandidates(setup, evaluator, candidates, bounds);
    if (!scored.ok()) return scored.status();
    std::vector<double> costs(candidates.size());
    double feasible_sum = 0.0;  // the candidates that ran to the end and are feasible
    int feasible = 0;
    const int iteration = swarm->iteration() + 1;  // 1-based: the generation being told
    std::string rows;
    for (size_t i = 0; i < candidates.size(); ++i) {
      const ScoredCandidate& c = (*scored)[i];
      // A pruned candidate's cost is a lower bound >= its personal best: told as +inf, it changes
      // the swarm exactly as its full cost would (nothing), and stays out of the mean. With
      // constraints, an infeasible one is ranked by Deb's rules (SwarmCost).
      costs[i] = SwarmCost(c);
      if (c.status == sim::EpisodeStatus::kOk && c.violation == 0.0) {
        feasible_sum += c.objectives[0];
        ++feasible;
      }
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
    swarm->Tell(costs);
    evaluations += static_cast<int64_t>(candidates.size());
    evaluations_this_session += static_cast<int64_t>(candidates.size());
    const pso::IterationRecord& record = swarm->history().back();
    const double now = elapsed();
    // With constraints: costs of feasible candidates only (an infeasible best is "inf": none is
    // feasible yet), the mean over the feasible ones that ran to the end (NaN: none did).
    const double mean_cost =
        !setup.constrained() ? record.mean_cost
        : feasible > 0       ? feasible_sum / feasible
                             : std::numeric_limits<double>::quiet_NaN();
    std::string history_row = std::to_string(iteration) + "," +
                              Exact(FeasibleCost(record.best_cost)) + "," + Exact(mean_cost) +
                              "," + std::to_string(evaluations) + "," +
                              std::to_string(cache_hits());
    if (swarm->count() > 1) {
      for (int j = 0; j < swarm->count(); ++j) {
        history_row += "," + Exact(FeasibleCost(swarm->island(j).best_cost()));
      }
    }
    history_row += "," + Exact(now) + "\n";
    if (Status s = SubmitIteration(
            writer, evaluations_csv, history, std::move(rows), std::move(history_row),
            checkpoint_path,
            MakeCheckpoint(result, setup, *swarm, evaluations, cache_hits(), now));
        !s.ok()) {
      return s;
    }
    if (Status s = CheckTheSearchCanLearn(setup, iteration, *scored); !s.ok()) return s;
    if (observer != nullptr) {
      IterationReport report;
      report.run_id = result.run_id;
      report.iteration = swarm->iteration();
      report.max_iterations = setup.swarm.max_iterations;
      report.best_cost = FeasibleCost(swarm->best_cost());
      report.cost_label = "best " + ObjectiveLabel(setup.objectives[0]);
      report.mean_cost = mean_cost;
      report.best_position = swarm->best_position();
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

  if (Status s = writer.Flush(); !s.ok()) return s;
  result.best_cost = swarm->best_cost();
  // An infeasible best (no feasible candidate was found): its violation, and its cost once the
  // final scores have it (unknown until then: +inf).
  result.best_violation = ViolationOfCost(result.best_cost);
  result.best_cost = FeasibleCost(result.best_cost);
  result.best_position = swarm->best_position();
  result.at_bounds = GainsAtBounds(setup, result.best_position);
  result.objective = ObjectiveLabel(setup.objectives[0]);
  result.iterations = swarm->iteration();
  result.evaluations = evaluations;
  result.cache_hits = cache_hits();
  result.episodes = result.evaluations * static_cast<int64_t>(setup.scenarios.size());
  result.elapsed_s = elapsed();
  const bool finished = result.stop_reason != pso::StopReason::kNone;
  std::optional<FinalScores> scores;
  if (finished && options.final_metrics && swarm->has_best()) {
    scores = FinalizeScores(setup, result);
    if (result.best_violation > 0.0) result.best_cost = scores->best.cost();
  }
  if (Status s = results::WriteBestRecord((dir / "best.json").string(),
                                          MakeBestRecord(result, setup, finished));
      !s.ok()) {
    return s;
  }
  if (scores) {
    if (Status s = WriteFinalMetrics(dir, setup, *scores); !s.ok()) return s;
  }
  if (observer != nullptr) observer->OnIteration(FinalReport(result, setup, setup.swarm.max_iterations));
  return result;
}

void ProgressPrinter::OnIteration(const IterationReport& r) {
  if (quiet_ || r.finished) return;
  std::string gains;
  for (size_t i = 0; i < r.best_position.size() && r.names != nullptr; ++i) {
    char item[64];
    std::snprintf(item, sizeof item, "%s%s=%.6g", i ? " " : "", (*r.names)[i].c_str(),
                  r.best_position[i]);
    gains += item;
  }
  std::fprintf(stderr,
               "iter %4d/%d  best %.8g  [%s]  candidates %" PRId64 "  episodes %" PRId64
               " (%" PRId64 " from the cache)  simulated %.0f/s  %.2f s\n",
               r.iteration, r.max_iterations, r.best_cost, gains.c_str(), r.evaluations,
               r.episodes, r.cache_hits, r.simulated_per_s, r.elapsed_s);
}

}  // namespace dptune
