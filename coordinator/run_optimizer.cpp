#include "coordinator/run_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "coordinator/pso/swarm_state_proto.hpp"
#include "coordinator/results/pareto_csv.hpp"

namespace dptune {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A swarm cost as outputs show a cost: an infeasible candidate's (kInfeasibleCost and above) as
// +inf, "no feasible candidate" (its violation is shown apart).
double FeasibleCost(double swarm_cost) {
  return IsInfeasibleCost(swarm_cost) ? kInfinity : swarm_cost;
}

// The single-objective PSO: one swarm, or islands with migration (optimizer.islands).
class SwarmOptimizer final : public RunOptimizer {
 public:
  SwarmOptimizer(const RunSetup& setup, pso::Islands swarm)
      : setup_(setup), swarm_(std::move(swarm)) {}

  int iteration() const override { return swarm_.iteration(); }
  int max_iterations() const override { return setup_.swarm.max_iterations; }
  int candidates_per_iteration() const override {
    return setup_.swarm.swarm_size * setup_.islands.islands;
  }
  pso::StopReason CheckStop(double elapsed_s) const override {
    return swarm_.CheckStop(elapsed_s);
  }
  std::vector<std::vector<double>> Ask() override { return swarm_.Ask(); }
  // A candidate only matters if it beats its particle's personal best. One at that best's very
  // position cannot: an episode is a function of its gains alone, bit for bit (the lanes' and the
  // workers' bit-for-bit tests), so it would cost exactly the best, which is not better. Its bound
  // is 0, and its episodes stop after their first step (docs/pruning.md).
  std::vector<double> PruneBounds() const override {
    std::vector<double> bounds = swarm_.PersonalBestCosts();
    const std::vector<bool> at_best = swarm_.AtPersonalBest();
    for (size_t i = 0; i < bounds.size(); ++i) {
      if (at_best[i]) bounds[i] = 0.0;
    }
    return bounds;
  }

  IterationSummary Tell(const std::vector<ScoredCandidate>& scored) override {
    std::vector<double> costs(scored.size());
    double feasible_sum = 0.0;  // the candidates that ran to the end and are feasible
    int feasible = 0;
    for (size_t i = 0; i < scored.size(); ++i) {
      const ScoredCandidate& c = scored[i];
      // A pruned candidate's cost is a lower bound >= its personal best: told as +inf, it changes
      // the swarm exactly as its full cost would (nothing), and stays out of the mean. With
      // constraints, an infeasible one is ranked by Deb's rules (SwarmCost).
      costs[i] = SwarmCost(c);
      if (c.status == sim::EpisodeStatus::kOk && c.violation == 0.0) {
        feasible_sum += c.objectives[0];
        ++feasible;
      }
    }
    swarm_.Tell(costs);
    IterationSummary summary;
    const pso::IterationRecord& record = swarm_.history().back();
    summary.best_cost = FeasibleCost(record.best_cost);
    summary.best_cost_now = FeasibleCost(swarm_.best_cost());
    // With constraints: the mean over the feasible candidates that ran to the end (NaN: none did).
    summary.mean_cost = !setup_.constrained() ? record.mean_cost
                        : feasible > 0        ? feasible_sum / feasible
                                              : kNaN;
    if (swarm_.count() > 1) {
      for (int j = 0; j < swarm_.count(); ++j) {
        summary.island_best_costs.push_back(FeasibleCost(swarm_.island(j).best_cost()));
      }
    }
    summary.best_position = swarm_.best_position();
    return summary;
  }

  std::string BestCostLabel() const override {
    return "best " + Label(setup_.objectives[0]);
  }
  results::HistoryCsv History() const override { return {swarm_.count(), false}; }

  void SaveState(pb::Checkpoint* checkpoint) const override {
    pso::ToProto(swarm_.island(0).State(), checkpoint->mutable_swarm());
    for (int j = 1; j < swarm_.count(); ++j) {
      pso::ToProto(swarm_.island(j).State(), checkpoint->add_more_islands());
    }
  }

  OptimizerBest Best() const override {
    // An infeasible best (no feasible candidate was found) keeps its violation; its cost is
    // unknown (+inf) until the final scores have it.
    return {swarm_.best_position(), FeasibleCost(swarm_.best_cost()),
            ViolationOfCost(swarm_.best_cost())};
  }
  Status Conclude(results::ResultsDir&, results::BestRecord&) const override {
    return Status::Ok();
  }
  std::optional<std::pair<int, double>> Front() const override { return std::nullopt; }

 private:
  const RunSetup& setup_;
  pso::Islands swarm_;
};

// MOPSO with a Pareto archive (cost.objectives lists two or more). Its best is the front's member
// with equal normalised weights; the end of a run writes the front (pareto.csv).
class ParetoOptimizer final : public RunOptimizer {
 public:
  ParetoOptimizer(const RunSetup& setup, pso::MultiObjectiveSwarm swarm)
      : setup_(setup),
        swarm_(std::move(swarm)),
        weights_(setup.objectives.size(), 1.0 / static_cast<double>(setup.objectives.size())) {}

  int iteration() const override { return swarm_.iteration(); }
  int max_iterations() const override { return setup_.mopso.max_iterations; }
  int candidates_per_iteration() const override { return setup_.mopso.swarm_size; }
  pso::StopReason CheckStop(double) const override {
    return swarm_.Done() ? pso::StopReason::kMaxIterations : pso::StopReason::kNone;
  }
  std::vector<std::vector<double>> Ask() override { return swarm_.Ask(); }
  std::vector<double> PruneBounds() const override { return {}; }

  IterationSummary Tell(const std::vector<ScoredCandidate>& scored) override {
    std::vector<std::vector<double>> objectives;
    double sum = 0.0;
    int finite = 0;
    for (const ScoredCandidate& c : scored) {
      objectives.push_back(c.objectives);
      if (std::isfinite(c.objectives[0])) {
        sum += c.objectives[0];
        ++finite;
      }
    }
    swarm_.Tell(objectives);
    IterationSummary summary;
    summary.best_cost = LowestFirst();
    summary.best_cost_now = summary.best_cost;
    summary.mean_cost = finite > 0 ? sum / finite : kNaN;
    summary.front_size = static_cast<int64_t>(swarm_.archive().points().size());
    return summary;
  }

  std::string BestCostLabel() const override {
    return "front's lowest " + Label(setup_.objectives[0]);
  }
  results::HistoryCsv History() const override { return {1, true}; }
  void SaveState(pb::Checkpoint* checkpoint) const override {
    pso::ToProto(swarm_.State(), checkpoint->mutable_mopso());
  }

  OptimizerBest Best() const override {
    if (swarm_.archive().empty()) return {{}, kInfinity, 0.0};
    const pso::ParetoPoint& pick = swarm_.archive().PickByWeights(weights_);
    return {pick.position, pick.objectives[0], 0.0};
  }

  // pareto.csv: the front, sorted by the first objective.
  Status Conclude(results::ResultsDir& dir, results::BestRecord& best) const override {
    std::vector<pso::ParetoPoint> front = swarm_.archive().points();
    std::sort(front.begin(), front.end(), [](const auto& a, const auto& b) {
      return a.objectives[0] < b.objectives[0];
    });
    results::ParetoFront pareto{setup_.names, {}, {}};
    for (Objective o : setup_.objectives) pareto.objective_names.emplace_back(ToString(o));
    for (const pso::ParetoPoint& p : front) pareto.members.push_back({p.position, p.objectives});
    best.pareto_size = static_cast<int64_t>(front.size());
    best.pick_weights = weights_;
    return dir.WriteFile("pareto.csv", results::ParetoCsvText(pareto));
  }
  std::optional<std::pair<int, double>> Front() const override {
    return std::make_pair(static_cast<int>(swarm_.archive().points().size()), LowestFirst());
  }

 private:
  double LowestFirst() const {
    double lowest = kInfinity;
    for (const pso::ParetoPoint& p : swarm_.archive().points()) {
      lowest = std::min(lowest, p.objectives[0]);
    }
    return lowest;
  }

  const RunSetup& setup_;
  pso::MultiObjectiveSwarm swarm_;
  std::vector<double> weights_;
};

}  // namespace

Expected<std::unique_ptr<RunOptimizer>> MakeRunOptimizer(const RunSetup& setup) {
  if (setup.multi_objective()) {
    auto created = pso::MultiObjectiveSwarm::Create(setup.bounds, setup.mopso,
                                                    static_cast<int>(setup.objectives.size()));
    if (!created.ok()) return created.status().WithContext(setup.source);
    return std::unique_ptr<RunOptimizer>(new ParetoOptimizer(setup, std::move(*created)));
  }
  auto created = pso::Islands::Create(setup.bounds, setup.swarm, setup.islands);
  if (!created.ok()) return created.status().WithContext(setup.source);
  return std::unique_ptr<RunOptimizer>(new SwarmOptimizer(setup, std::move(*created)));
}

Expected<std::unique_ptr<RunOptimizer>> RestoreRunOptimizer(const RunSetup& setup,
                                                            const pb::Checkpoint& checkpoint) {
  if (setup.multi_objective()) {
    auto state = pso::FromProto(checkpoint.mopso());
    if (!state.ok()) return state.status();
    auto swarm = pso::MultiObjectiveSwarm::Restore(
        setup.bounds, setup.mopso, static_cast<int>(setup.objectives.size()), *state);
    if (!swarm.ok()) return swarm.status();
    return std::unique_ptr<RunOptimizer>(new ParetoOptimizer(setup, std::move(*swarm)));
  }
  std::vector<pso::SwarmState> states;
  auto state = pso::FromProto(checkpoint.swarm());
  if (!state.ok()) return state.status();
  states.push_back(std::move(*state));
  for (const pb::SwarmState& island : checkpoint.more_islands()) {
    auto more = pso::FromProto(island);
    if (!more.ok()) return more.status();
    states.push_back(std::move(*more));
  }
  auto swarm = pso::Islands::Restore(setup.bounds, setup.swarm, setup.islands, states);
  if (!swarm.ok()) return swarm.status();
  return std::unique_ptr<RunOptimizer>(new SwarmOptimizer(setup, std::move(*swarm)));
}

}  // namespace dptune
