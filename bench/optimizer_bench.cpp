// The optimiser benchmark (issue 15): dptune's swarm variants, and pagmo2's PSO and CMA-ES when
// the build found Debian's libpagmo-dev, over several seeds on the shipped tunable configs, with
// the cache off so that every evaluation is a simulated candidate. Every optimiser minimises the
// same objective: the cost `run --in-process` gives a candidate (ScoreCandidates, objective 0).
//
// Per problem it prints one row per variant: the best cost at the budget (median, min, max over
// the seeds), the evaluations each seed needed to come within 1 % and 0.1 % of the best known
// cost (median; "-" when at least half the seeds never did), how many seeds ended within 0.01 %,
// and the median evaluations a dptune variant spent until its own stopping rules ended it.
//
// The budget B of a problem is the median number of evaluations today's rule (CLAMP bounds,
// GLOBAL topology, the config's stopping rules) spends on it, as issue 15 compares; every
// optimiser's "best at B" is its best of its first B evaluations. dptune variants run until their
// config's stopping rules end them (they may go past B: the "own stop" columns); pagmo's get
// exactly B. The best known cost is the lowest cost any run of this invocation found.
//
// With --islands K it runs the islands study instead (IslandsStudy below).
//
// Counts, not times: the figures do not depend on the machine's load.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#ifdef DPTUNE_HAVE_PAGMO
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/pso.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#endif

#include "coordinator/local_evaluator.hpp"
#include "coordinator/pso/islands.hpp"
#include "coordinator/pso/swarm.hpp"
#include "config/run_setup.hpp"
#include "coordinator/scoring.hpp"

namespace {

using dptune::RunSetup;
using Point = std::vector<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The costs of one run's evaluations, in the order they were asked.
using Trace = std::vector<double>;

/// The objective every optimiser sees: candidates in, objective-0 costs out (failures +inf).
class Objective {
 public:
  Objective(const RunSetup& setup, int threads)
      : setup_(setup), local_(setup.ScenarioEpisodes(), setup.names, threads) {}

  std::vector<double> Costs(const std::vector<Point>& candidates) {
    auto scored = dptune::ScoreCandidates(setup_, local_, candidates);
    if (!scored.ok()) {
      std::fprintf(stderr, "optimizer_bench: %s\n", scored.status().message().c_str());
      std::exit(1);
    }
    std::vector<double> costs;
    for (const auto& s : *scored) {
      const double c = s.objectives.front();
      costs.push_back(std::isfinite(c) ? c : kInf);
    }
    return costs;
  }

 private:
  const RunSetup& setup_;
  dptune::LocalEvaluator local_;
};

struct Variant {
  std::string name;
  bool pagmo = false;
  dptune::pso::Variant variant = dptune::pso::Variant::kGlobalBest;
  dptune::pso::BoundHandling bounds = dptune::pso::BoundHandling::kClamp;
  dptune::pso::Topology topology = dptune::pso::Topology::kGlobal;
};

std::vector<Variant> DptuneVariants() {
  using dptune::pso::BoundHandling;
  using dptune::pso::Topology;
  const dptune::pso::Variant gbest = dptune::pso::Variant::kGlobalBest;
  const dptune::pso::Variant matlab = dptune::pso::Variant::kMatlab;
  return {
      {"gbest clamp global (today)", false, gbest, BoundHandling::kClamp, Topology::kGlobal},
      {"gbest reflect global", false, gbest, BoundHandling::kReflect, Topology::kGlobal},
      {"gbest random_back global", false, gbest, BoundHandling::kRandomBack, Topology::kGlobal},
      {"gbest clamp ring", false, gbest, BoundHandling::kClamp, Topology::kRing},
      {"gbest reflect ring", false, gbest, BoundHandling::kReflect, Topology::kRing},
      {"gbest random_back ring", false, gbest, BoundHandling::kRandomBack, Topology::kRing},
      {"gbest reflect random", false, gbest, BoundHandling::kReflect, Topology::kRandom},
      {"gbest random_back random", false, gbest, BoundHandling::kRandomBack, Topology::kRandom},
      {"matlab clamp", false, matlab, BoundHandling::kClamp, Topology::kGlobal},
      {"matlab random_back", false, matlab, BoundHandling::kRandomBack, Topology::kGlobal},
  };
}

/// One dptune run until its own stopping rules end it.
Trace RunDptune(const RunSetup& setup, const Variant& v, uint64_t seed, Objective& objective) {
  dptune::pso::SwarmOptions options = setup.swarm;
  options.variant = v.variant;
  options.bound_handling = v.bounds;
  options.topology = v.topology;
  options.seed = seed;
  options.max_wall_time_s = 0.0;
  auto swarm = dptune::pso::Swarm::Create(setup.bounds, options);
  if (!swarm.ok()) {
    std::fprintf(stderr, "optimizer_bench: %s\n", swarm.status().message().c_str());
    std::exit(1);
  }
  Trace trace;
  while (swarm->CheckStop(0.0) == dptune::pso::StopReason::kNone) {
    const std::vector<double> costs = objective.Costs(swarm->Ask());
    trace.insert(trace.end(), costs.begin(), costs.end());
    swarm->Tell(costs);
  }
  return trace;
}

#ifdef DPTUNE_HAVE_PAGMO
/// The objective as a pagmo problem; every fitness call is appended to a shared trace.
struct PagmoProblem {
  Objective* objective = nullptr;
  std::shared_ptr<Trace> trace;
  dptune::pso::Bounds bounds;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    const double cost = objective->Costs({x}).front();
    trace->push_back(cost);
    // pagmo compares with <; a failed candidate must lose to every finite one.
    return {std::isfinite(cost) ? cost : std::numeric_limits<double>::max()};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {bounds.lower, bounds.upper};
  }
};

/// pagmo2's PSO (its defaults: canonical constriction variant 5, lbest neighbourhood of 4) with
/// the config's swarm size, or its CMA-ES with the usual population 4 + floor(3 ln d); both get
/// exactly `budget` evaluations (the initial population included).
Trace RunPagmo(const RunSetup& setup, const std::string& which, uint64_t seed, int budget,
               Objective& objective) {
  auto trace = std::make_shared<Trace>();
  pagmo::problem problem(PagmoProblem{&objective, trace, setup.bounds});
  const int d = setup.bounds.dimension();
  const int size = which == "pso" ? setup.swarm.swarm_size
                                  : std::max(5, 4 + static_cast<int>(3.0 * std::log(d)));
  const unsigned generations = static_cast<unsigned>(std::max(1, (budget - size) / size));
  pagmo::population population(problem, static_cast<pagmo::population::size_type>(size),
                               static_cast<unsigned>(seed));
  if (which == "pso") {
    pagmo::pso algorithm(generations, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, 4u, false,
                         static_cast<unsigned>(seed));
    algorithm.evolve(population);
  } else {
    // ftol/xtol 1e-12 so that it spends its budget rather than stopping on a 1e-6 plateau;
    // force_bounds keeps every candidate inside the box as dptune's are.
    pagmo::cmaes algorithm(generations, -1, -1, -1, -1, 0.5, 1e-12, 1e-12, false, true,
                           static_cast<unsigned>(seed));
    algorithm.evolve(population);
  }
  return *trace;
}
#endif

double BestOfFirst(const Trace& trace, std::size_t n) {
  double best = kInf;
  for (std::size_t i = 0; i < std::min(n, trace.size()); ++i) best = std::min(best, trace[i]);
  return best;
}

/// Evaluations until the running best is within `fraction` of `best_known`; 0 if never.
std::size_t EvaluationsTo(const Trace& trace, double best_known, double fraction) {
  const double target = best_known + fraction * std::abs(best_known);
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (trace[i] <= target) return i + 1;
  }
  return 0;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Median of counts where 0 = never: "-" when at least half never got there.
std::string MedianCount(const std::vector<std::size_t>& counts) {
  std::vector<double> v;
  for (std::size_t c : counts) v.push_back(c == 0 ? kInf : static_cast<double>(c));
  const double m = Median(v);
  if (!std::isfinite(m)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.0f", m);
  return buffer;
}


/// The islands study (issue 15): on a cluster of `slots` equal worker slots an iteration of a
/// batch of b candidates takes ceil(b / slots) episode times ("rounds"; uniform episode costs, no
/// imbalance: a model, stated as one). One swarm runs until its own stopping rules end it; K
/// islands then get the same number of rounds (equal wall time). Prints the best cost each
/// reaches, per seed summarised.
void IslandsStudy(const RunSetup& setup, int seeds, const std::vector<int>& slot_counts, int k,
                  int migration, Objective& objective) {
  struct Run {
    double best = kInf;
    long rounds = 0;
    long evaluations = 0;
    std::vector<std::pair<long, double>> trace;  ///< (iterations so far, best) after each one
  };
  auto run = [&](int islands, uint64_t seed, int slots, long max_rounds) {
    dptune::pso::SwarmOptions options = setup.swarm;
    options.seed = seed;
    options.max_wall_time_s = 0.0;
    if (max_rounds > 0) options.max_iterations = dptune::pso::kMaxIterationCount;
    auto swarm = dptune::pso::Islands::Create(setup.bounds, options, {islands, migration});
    if (!swarm.ok()) {
      std::fprintf(stderr, "optimizer_bench: %s\n", swarm.status().message().c_str());
      std::exit(1);
    }
    Run r;
    const long per_iteration =
        (static_cast<long>(swarm->Ask().size()) + slots - 1) / static_cast<long>(slots);
    while (swarm->CheckStop(0.0) == dptune::pso::StopReason::kNone &&
           (max_rounds == 0 || r.rounds + per_iteration <= max_rounds)) {
      const std::vector<double> costs = objective.Costs(swarm->Ask());
      swarm->Tell(costs);
      r.rounds += per_iteration;
      r.evaluations += static_cast<long>(costs.size());
      r.trace.emplace_back(swarm->iteration(), swarm->best_cost());
    }
    r.best = swarm->best_cost();
    return r;
  };
  // The single swarm's runs do not depend on the slot count: run them once, count rounds per slots.
  std::vector<Run> alone;
  for (int seed = 1; seed <= seeds; ++seed) {
    alone.push_back(run(1, static_cast<uint64_t>(seed), 1, 0));
    std::fprintf(stderr, "islands study: one swarm, seed %d done\n", seed);
  }
  for (int slots : slot_counts) {
    std::vector<Run> one = alone, many;
    const long per_iteration = (setup.swarm.swarm_size + slots - 1) / slots;
    for (Run& r : one) r.rounds = r.evaluations / setup.swarm.swarm_size * per_iteration;
    std::vector<double> rounds;
    for (const Run& r : one) rounds.push_back(static_cast<double>(r.rounds));
    const long budget = static_cast<long>(Median(rounds));
    for (int seed = 1; seed <= seeds; ++seed) {
      many.push_back(run(k, static_cast<uint64_t>(seed), slots, budget));
      std::fprintf(stderr, "islands study: %d islands, %d slots, seed %d done\n", k, slots, seed);
    }
    double best_known = kInf;
    for (const auto* runs : {&one, &many}) {
      for (const Run& r : *runs) best_known = std::min(best_known, r.best);
    }
    std::printf("\n### islands study: %d slots, %d gains, swarm %d, %d islands every %d "
                "iterations, equal wall time = %ld rounds\n\n",
                slots, setup.bounds.dimension(), setup.swarm.swarm_size, k, migration, budget);
    std::printf("| run | best: median | min | max | gap of the median to the best seen | "
                "evaluations (median) | slot use | rounds to 0.01 %% of the best seen "
                "(median) |\n|---|---|---|---|---|---|---|---|\n");
    for (const auto& [name, runs] :
         {std::pair{std::string("1 swarm, own stop"), &one},
          std::pair{std::to_string(k) + " islands, same rounds", &many}}) {
      std::vector<double> best, evals, to_target;
      double slot_use = 0.0;
      const long rounds_per_iteration =
          (static_cast<long>(setup.swarm.swarm_size) * (runs == &one ? 1 : k) + slots - 1) / slots;
      for (const Run& r : *runs) {
        double reached = kInf;
        for (const auto& [iteration, b] : r.trace) {
          if (b <= best_known + 1e-4 * std::abs(best_known)) {
            reached = static_cast<double>(iteration * rounds_per_iteration);
            break;
          }
        }
        to_target.push_back(reached);
        best.push_back(r.best);
        evals.push_back(static_cast<double>(r.evaluations));
        slot_use += static_cast<double>(r.evaluations) / static_cast<double>(r.rounds * slots);
      }
      const double median = Median(best);
      const double rounds_to_target = Median(to_target);
      std::printf("| %s | %.10g | %.10g | %.10g | %.2e | %.0f | %.0f %% | %s |\n", name.c_str(),
                  median, *std::min_element(best.begin(), best.end()),
                  *std::max_element(best.begin(), best.end()),
                  (median - best_known) / std::abs(best_known), Median(evals),
                  100.0 * slot_use / static_cast<double>(runs->size()),
                  std::isfinite(rounds_to_target)
                      ? std::to_string(static_cast<long>(rounds_to_target)).c_str()
                      : "-");
    }
    std::fflush(stdout);
  }
}

/// The variant comparison on one problem: every variant over seeds 1..`seeds`, one table.
void CompareVariants(const RunSetup& setup, const std::string& path,
                     const std::vector<Variant>& variants, int seeds, Objective& objective) {
  std::map<std::string, std::vector<Trace>> traces;
  // Today's rule first: it sets the budget.
  for (const Variant& v : variants) {
    if (v.pagmo) continue;
    for (int seed = 1; seed <= seeds; ++seed) {
      traces[v.name].push_back(RunDptune(setup, v, static_cast<uint64_t>(seed), objective));
    }
    std::fprintf(stderr, "%s: %s done\n", path.c_str(), v.name.c_str());
  }
  std::vector<double> today_lengths;
  for (const Trace& t : traces[variants.front().name]) {
    today_lengths.push_back(static_cast<double>(t.size()));
  }
  const auto budget = static_cast<std::size_t>(Median(today_lengths));
#ifdef DPTUNE_HAVE_PAGMO
  for (const Variant& v : variants) {
    if (!v.pagmo) continue;
    const std::string which = v.name.find("cmaes") != std::string::npos ? "cmaes" : "pso";
    for (int seed = 1; seed <= seeds; ++seed) {
      traces[v.name].push_back(RunPagmo(setup, which, static_cast<uint64_t>(seed),
                                        static_cast<int>(budget), objective));
    }
    std::fprintf(stderr, "%s: %s done\n", path.c_str(), v.name.c_str());
  }
#endif
  double best_known = kInf;
  for (const auto& [name, runs] : traces) {
    for (const Trace& t : runs) best_known = std::min(best_known, BestOfFirst(t, t.size()));
  }

  std::printf("\n### %s: %d gains, budget %zu evaluations, best known cost %.10g\n\n",
              path.c_str(), setup.bounds.dimension(), budget, best_known);
  std::printf("| variant | best at budget: median | min | max | evals to 1 %% | to 0.1 %% "
              "| seeds within 0.01 %% at budget | own stop: evals | own stop: within 0.01 %% |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const Variant& v : variants) {
    const auto& runs = traces[v.name];
    std::vector<double> at_budget, lengths;
    std::vector<std::size_t> to1, to01;
    int within = 0, within_own = 0;
    for (const Trace& t : runs) {
      const double b = BestOfFirst(t, budget);
      at_budget.push_back(b);
      lengths.push_back(static_cast<double>(t.size()));
      to1.push_back(EvaluationsTo(t, best_known, 0.01));
      to01.push_back(EvaluationsTo(t, best_known, 0.001));
      if (b <= best_known + 1e-4 * std::abs(best_known)) ++within;
      if (BestOfFirst(t, t.size()) <= best_known + 1e-4 * std::abs(best_known)) ++within_own;
    }
    std::printf("| %s | %.8g | %.8g | %.8g | %s | %s | %d of %zu | %s | %s |\n", v.name.c_str(),
                Median(at_budget), *std::min_element(at_budget.begin(), at_budget.end()),
                *std::max_element(at_budget.begin(), at_budget.end()),
                MedianCount(to1).c_str(), MedianCount(to01).c_str(), within, runs.size(),
                v.pagmo ? "-" : std::to_string(static_cast<long>(Median(lengths))).c_str(),
                v.pagmo ? "-" : (std::to_string(within_own) + " of " +
                                 std::to_string(runs.size())).c_str());
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Compares optimiser variants on the shipped tunable configs (issue 15)."};
  std::vector<std::string> configs = {"configs/paper.textproto", "configs/sea-states.textproto",
                                      "configs/all-gains.textproto"};
  int seeds = 5;
  int threads = 2;
  std::vector<std::string> only;
  app.add_option("--config", configs, "config files to tune (repeatable)")->capture_default_str();
  app.add_option("--seeds", seeds, "seeds 1..N per variant")->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--threads", threads, "episode threads")->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--variant", only, "run only variants whose name contains this (repeatable)");
  int islands = 0;
  int migration = 10;
  std::vector<int> slots = {16};
  app.add_option("--islands", islands,
                 "instead of the variants: the islands study with this many islands")
      ->check(CLI::Range(2, 4096));
  app.add_option("--migration-interval", migration, "islands study: M")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--slots", slots, "islands study: worker slots of the modelled cluster")
      ->check(CLI::Range(1, 1000000))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::vector<Variant> variants = DptuneVariants();
#ifdef DPTUNE_HAVE_PAGMO
  variants.push_back({"pagmo2 pso", true});
  variants.push_back({"pagmo2 cmaes", true});
#else
  std::printf("(built without libpagmo-dev: no pagmo2 rows)\n");
#endif
  if (!only.empty()) {
    std::erase_if(variants, [&](const Variant& v) {
      if (v.name.find("(today)") != std::string::npos) return false;  // the budget needs it
      return std::none_of(only.begin(), only.end(), [&](const std::string& o) {
        return v.name.find(o) != std::string::npos;
      });
    });
  }

  for (const std::string& path : configs) {
    auto setup = dptune::LoadRunSetup(path, std::nullopt);
    if (!setup.ok()) {
      std::fprintf(stderr, "optimizer_bench: %s\n", setup.status().message().c_str());
      return 2;
    }
    setup->cache = false;
    Objective objective(*setup, threads);
    if (islands > 0) {
      std::printf("\n## %s\n", path.c_str());
      IslandsStudy(*setup, seeds, slots, islands, migration, objective);
    } else {
      CompareVariants(*setup, path, variants, seeds, objective);
    }
  }
  return 0;
}
