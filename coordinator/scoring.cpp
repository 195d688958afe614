#include "coordinator/scoring.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/check.hpp"
#include "common/field_error.hpp"

namespace dptune {

Expected<std::vector<ScoredCandidate>> ScoreCandidates(
    const RunSetup& setup, Evaluator& evaluator,
    const std::vector<std::vector<double>>& candidates, std::span<const double> bounds) {
  DPTUNE_CHECK(bounds.empty() || bounds.size() == candidates.size());
  const size_t scenarios = setup.scenarios.size();
  std::vector<double> weights(scenarios);
  for (size_t s = 0; s < scenarios; ++s) weights[s] = setup.scenarios[s].weight;
  const Objective objective = setup.objectives.front();
  std::vector<EpisodeOutcome> all(candidates.size() * scenarios);  // [i * scenarios + s]
  if (bounds.empty() || scenarios == 1) {
    // Every (candidate, scenario) in one batch.
    std::vector<EvaluationJob> jobs;
    jobs.reserve(candidates.size() * scenarios);
    for (size_t i = 0; i < candidates.size(); ++i) {
      for (size_t s = 0; s < scenarios; ++s) {
        EvaluationJob& job = jobs.emplace_back(EvaluationJob{candidates[i], static_cast<int>(s)});
        job.bound_on = IntegralOf(objective);
        if (!bounds.empty()) job.cost_bound = ScenarioBound(setup.aggregation, {}, weights, bounds[i]);
      }
    }
    auto evaluated = evaluator.Evaluate(jobs);
    if (!evaluated.ok()) return evaluated.status();
    all = std::move(*evaluated);
  } else {
    // Pruning over several scenarios: the cases in config order, one batch per case (all the
    // candidates' episodes of it), so that each case's bound counts what the cases before it
    // gave (docs/pruning.md). A candidate already sure to reach its bound gets 0: its episode
    // stops after one step.
    std::vector<std::vector<double>> before(candidates.size());
    for (size_t s = 0; s < scenarios; ++s) {
      std::vector<EvaluationJob> jobs;
      jobs.reserve(candidates.size());
      for (size_t i = 0; i < candidates.size(); ++i) {
        EvaluationJob& job = jobs.emplace_back(EvaluationJob{candidates[i], static_cast<int>(s)});
        job.bound_on = IntegralOf(objective);
        job.cost_bound = ScenarioBound(setup.aggregation, before[i], weights, bounds[i]);
      }
      auto evaluated = evaluator.Evaluate(jobs);
      if (!evaluated.ok()) return evaluated.status();
      for (size_t i = 0; i < candidates.size(); ++i) {
        before[i].push_back(ObjectiveValue((*evaluated)[i], objective));
        all[i * scenarios + s] = std::move((*evaluated)[i]);
      }
    }
  }

  std::vector<ScoredCandidate> scored(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    ScoredCandidate& out = scored[i];
    const EpisodeOutcome* first = &all[i * scenarios];
    out.cached = true;
    out.worker = first[0].worker;
    for (size_t s = 0; s < scenarios; ++s) {
      out.cached = out.cached && first[s].cached;
      if (!first[s].cached) {
        out.rhs_evaluations += first[s].rhs_evaluations;
        if (first[s].status == sim::EpisodeStatus::kPruned) ++out.episodes_pruned;
      }
      // Pruned wins (a resume refills a pruned row's cases as pruned), then the first failure.
      if (out.status == sim::EpisodeStatus::kPruned) continue;
      if (first[s].status == sim::EpisodeStatus::kPruned || out.status == sim::EpisodeStatus::kOk) {
        out.status = first[s].status;
      }
    }
    if (out.status == sim::EpisodeStatus::kOk) {
      for (size_t s = 0; s < scenarios; ++s) out.violation += first[s].violation;
    }
    const std::span<const EpisodeOutcome> evaluations(first, scenarios);
    for (size_t k = 0; k < setup.objectives.size(); ++k) {
      out.objectives.push_back(ScoreOverScenarios(setup.objectives[k], setup.aggregation,
                                                  evaluations, weights,
                                                  k == 0 ? &out.per_scenario : nullptr));
    }
  }
  return scored;
}

double SwarmCost(const ScoredCandidate& c) {
  if (c.status != sim::EpisodeStatus::kOk) return std::numeric_limits<double>::infinity();
  if (c.violation > 0.0) return kInfeasibleCost * (1.0 + c.violation);
  return std::min(c.objectives[0], kInfeasibleCost);
}

bool IsInfeasibleCost(double swarm_cost) {
  return std::isfinite(swarm_cost) && swarm_cost >= kInfeasibleCost;
}

double ViolationOfCost(double swarm_cost) {
  return IsInfeasibleCost(swarm_cost) ? swarm_cost / kInfeasibleCost - 1.0 : 0.0;
}

double ScoreOverScenarios(Objective objective, Aggregation aggregation,
                          std::span<const EpisodeOutcome> evaluations,
                          std::span<const double> weights, std::vector<double>* per_scenario) {
  std::vector<double> values(evaluations.size());
  for (size_t s = 0; s < evaluations.size(); ++s) {
    values[s] = ObjectiveValue(evaluations[s], objective);
  }
  const double score = values.size() == 1 ? values[0] : Aggregate(aggregation, values, weights);
  if (per_scenario != nullptr) *per_scenario = std::move(values);
  return score;
}

GainSetScore ScoreGainSet(const Scoring& scoring) {
  GainSetScore score;
  std::vector<EpisodeOutcome> evaluations;
  std::vector<double> weights;
  for (const ScenarioSpec& s : scoring.scenarios) {
    CaseScore c;
    c.name = s.name;
    c.weight = s.weight;
    c.summary = SimulateWithMetrics(s.episode);
    evaluations.push_back(EvaluationOf(c.summary.result));
    weights.push_back(s.weight);
    score.cases.push_back(std::move(c));
  }
  for (Objective o : scoring.objectives) {
    std::vector<double> per_case;
    score.objectives.push_back(
        ScoreOverScenarios(o, scoring.aggregation, evaluations, weights, &per_case));
    for (size_t s = 0; s < per_case.size(); ++s) score.cases[s].objectives.push_back(per_case[s]);
  }
  return score;
}

nlohmann::json CasesToJson(const GainSetScore& score, const Scoring& scoring) {
  nlohmann::json cases = nlohmann::json::array();
  for (const CaseScore& c : score.cases) {
    nlohmann::json j = {{"name", c.name}, {"weight", c.weight}, {"cost", NumberOrNull(c.objectives[0])}};
    for (size_t k = 0; k < scoring.objectives.size(); ++k) {
      j[std::string(ToString(scoring.objectives[k]))] = NumberOrNull(c.objectives[k]);
    }
    const nlohmann::json summary = SummaryToJson(c.summary);
    for (auto it = summary.begin(); it != summary.end(); ++it) {
      if (!j.contains(it.key())) j[it.key()] = it.value();
    }
    cases.push_back(std::move(j));
  }
  return cases;
}

results::EvaluationsCsv EvaluationsCsvOf(const RunSetup& setup) {
  std::vector<std::string> cases;
  if (setup.scenarios.size() > 1) {
    for (const ScenarioSpec& s : setup.scenarios) cases.push_back(s.name);
  }
  std::vector<std::string> objectives;
  if (setup.multi_objective()) {
    for (Objective o : setup.objectives) objectives.emplace_back(ToString(o));
  }
  return results::EvaluationsCsv(setup.names, std::move(cases), std::move(objectives),
                                 setup.constrained());
}

results::EvaluationRowView EvaluationRowOf(int iteration, size_t particle,
                                           const std::vector<double>& values,
                                           const ScoredCandidate& scored) {
  return {iteration,      particle,           values,            scored.objectives[0],
          scored.status,  scored.cached,      scored.worker,     scored.per_scenario,
          scored.objectives, scored.violation};
}

nlohmann::json GainSetScoreToJson(const GainSetScore& score, const Scoring& scoring) {
  nlohmann::json j;
  j["cost"] = NumberOrNull(score.cost());
  j["objective"] = std::string(ToString(scoring.objectives.front()));
  j["aggregation"] = std::string(ToString(scoring.aggregation));
  for (size_t k = 0; k < scoring.objectives.size(); ++k) {
    j["objectives"][std::string(ToString(scoring.objectives[k]))] =
        NumberOrNull(score.objectives[k]);
  }
  j["cases"] = CasesToJson(score, scoring);
  return j;
}

Status SelectCase(const std::string& name, const std::string& source, Scoring& scoring) {
  if (name.empty()) return Status::Ok();
  std::string names;
  for (const ScenarioSpec& s : scoring.scenarios) {
    if (s.name == name) {
      const ScenarioSpec picked = s;
      scoring.scenarios = {picked};
      return Status::Ok();
    }
    names += (names.empty() ? "" : ", ") + s.name;
  }
  return InvalidArgument("--case " + name + ": " + source + " has no such case (its cases: " +
                         names + ")");
}

}  // namespace dptune
