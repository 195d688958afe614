#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/dds_common.hpp"
#include "common/files.hpp"
#include "common/run_id.hpp"
#include "coordinator/pso/pareto.hpp"
#include "coordinator/results/best_record.hpp"
#include "coordinator/results/pareto_csv.hpp"

namespace dptune::app {
namespace {

struct BestCommandOptions {
  std::string run_id;
  bool json = false;
  double timeout_s = 5.0;
  std::string dir;
  std::vector<double> weights;  ///< multi-objective runs: pick from pareto.csv by these weights
  int domain = 0;
  SecurityOptions security;
};

std::string Seconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", s);
  return buffer;
}

// The best.json fields a RunStatus sample carries, spelt as best.json spells them (the record's
// other fields stay out: the sample does not have them), then the live ones.
nlohmann::json ToBestJson(const messages::RunStatusMessage& r) {
  const std::string state(messages::ToString(r.state));
  results::BestRecord best;
  best.run_id = r.run_id;
  best.cost = r.best_cost;  // +inf (no result yet) is null
  for (size_t i = 0; i < r.gain_names.size() && i < r.best_gains.size(); ++i) {
    best.gains.emplace_back(r.gain_names[i], r.best_gains[i]);
  }
  best.iterations = static_cast<int>(r.iteration);
  best.evaluations = static_cast<int64_t>(r.evaluations);
  best.cache_hits = static_cast<int64_t>(r.cache_hits);
  best.stop_reason = state == "finished" || state == "failed" ? r.stop_reason : "running";
  best.seed = r.seed;
  best.elapsed_s = r.elapsed_s;
  best.state = state;
  const nlohmann::json record = results::ToJson(best);
  nlohmann::json j;
  for (const char* key : {"run_id", "cost", "gains", "iterations", "evaluations", "cache_hits",
                          "stop_reason", "seed", "elapsed_s", "state"}) {
    j[key] = record.at(key);
  }
  j["max_iterations"] = r.max_iterations;
  j["workers_alive"] = r.workers_alive;
  return j;
}

void PrintText(const nlohmann::json& j) {
  const std::string run_id = j.value("run_id", std::string("?"));
  std::printf("run %s (%s): ", run_id.c_str(), j.value("state", std::string("finished")).c_str());
  if (j.contains("cost") && j["cost"].is_number()) {
    std::printf("best ISE %.10g", j["cost"].get<double>());
  } else {
    std::printf("no best yet");
  }
  if (j.contains("gains") && j["gains"].is_object()) {
    for (const auto& [name, value] : j["gains"].items()) {
      if (value.is_number()) std::printf(" %s=%.10g", name.c_str(), value.get<double>());
    }
  }
  std::printf(" after %d iterations, %lld evaluations, %.2f s\n", j.value("iterations", 0),
              static_cast<long long>(j.value("evaluations", int64_t{0})),
              j.value("elapsed_s", 0.0));
}

// A multi-objective run: the member of DIR/pareto.csv that minimises the weighted sum of the
// objectives, each normalised to the front's range (the rule best.json's own pick uses, with
// equal weights). Fills j's gains and cost, and adds "objective_values" and "weights".
Status PickFromFront(const BestCommandOptions& o, const std::vector<std::string>& objective_names,
                     nlohmann::json& j) {
  const std::string path = (std::filesystem::path(o.dir) / "pareto.csv").string();
  if (!std::filesystem::exists(path)) {
    return InvalidArgument(path + ": cannot read: --weights picks from the Pareto front of a "
                                  "multi-objective run (cost.objectives)");
  }
  if (objective_names.size() < 2) {
    return InvalidArgument(o.dir + "/best.json: not a multi-objective run (no \"objectives\" list)");
  }
  if (o.weights.size() != objective_names.size()) {
    return InvalidArgument("--weights: " + std::to_string(o.weights.size()) +
                           " weights for " + std::to_string(objective_names.size()) +
                           " objectives (in the order of cost.objectives)");
  }
  double sum = 0.0;
  for (double w : o.weights) {
    if (!std::isfinite(w) || w < 0.0) return InvalidArgument("--weights: each must be >= 0");
    sum += w;
  }
  if (!(sum > 0.0)) return InvalidArgument("--weights: at least one must be > 0");
  auto file = results::ReadParetoCsv(path, objective_names);
  if (!file.ok()) return file.status();
  const size_t k = objective_names.size();
  pso::ParetoArchive front(1u << 20);
  for (results::ParetoMember& m : file->members) front.Insert({m.gains, m.objectives});
  if (front.empty()) return InvalidArgument(path + ": the front is empty");
  const pso::ParetoPoint& pick = front.PickByWeights(o.weights);
  j["gains"] = nlohmann::json::object();
  for (size_t d = 0; d < file->gain_names.size(); ++d) {
    j["gains"][file->gain_names[d]] = pick.position[d];
  }
  j["cost"] = pick.objectives[0];
  j["objective_values"] = nlohmann::json::object();
  for (size_t i = 0; i < k; ++i) j["objective_values"][objective_names[i]] = pick.objectives[i];
  j["weights"] = o.weights;
  return Status::Ok();
}

int BestFromDir(const BestCommandOptions& o) {
  auto best = results::ReadBestRecord((std::filesystem::path(o.dir) / "best.json").string());
  if (!best.ok()) return Fail(best.status());
  if (!o.run_id.empty() && best->run_id != o.run_id) {
    return Fail(InvalidArgument(o.dir + "/best.json: holds run " + best->run_id + ", not " +
                                o.run_id));
  }
  nlohmann::json j = results::ToJson(*best);
  if (!o.weights.empty()) {
    if (Status s = PickFromFront(o, best->objectives, j); !s.ok()) return Fail(s);
  }
  if (o.json) {
    nlohmann::json out;
    for (const char* key : {"run_id", "cost", "gains", "iterations", "evaluations", "cache_hits",
                            "stop_reason", "seed", "elapsed_s", "objective_values", "weights"}) {
      if (j.contains(key)) out[key] = j[key];
    }
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    PrintText(j);
  }
  return 0;
}

int RunBest(const BestCommandOptions& o) {
  if (!o.run_id.empty()) {
    if (Status s = CheckRunId(o.run_id); !s.ok()) return Fail(s);
  }
  if (!o.dir.empty()) return BestFromDir(o);
  if (!o.weights.empty()) {
    return Fail(InvalidArgument("--weights picks from a finished multi-objective run's pareto.csv: "
                                "use it with --dir DIR"));
  }
  auto participant = CreateQueryParticipant(o.domain, o.security);
  if (!participant.ok()) return Fail(participant.status());
  auto snapshot = ReadDomain(*participant, o.timeout_s, o.run_id, false);
  if (!snapshot.ok()) return Fail(snapshot.status());
  std::vector<messages::RunStatusMessage> runs;
  for (messages::RunStatusMessage& r : snapshot->runs) {
    if (o.run_id.empty() || r.run_id == o.run_id) runs.push_back(std::move(r));
  }
  if (runs.empty()) {
    return Fail(Unavailable(
        (o.run_id.empty() ? std::string("no run") : "no run " + o.run_id) + " on DDS domain " +
        std::to_string(o.domain) + " within " + Seconds(o.timeout_s) + " s (a finished run's best is in its results directory: dptune best --dir DIR)"));
  }
  if (o.json) {
    if (runs.size() == 1) {
      std::printf("%s\n", ToBestJson(runs[0]).dump(2).c_str());
    } else {
      nlohmann::json all = nlohmann::json::array();
      for (const messages::RunStatusMessage& r : runs) all.push_back(ToBestJson(r));
      std::printf("%s\n", all.dump(2).c_str());
    }
    return 0;
  }
  for (const messages::RunStatusMessage& r : runs) PrintText(ToBestJson(r));
  return 0;
}

}  // namespace

void AddBestCommand(CLI::App& app, Action& run) {
  auto o = std::make_shared<BestCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "best",
      "Print the best gains so far of a run on the DDS domain (any process, any time), or of a "
      "finished run's results directory (--dir)");
  cmd->add_option("--run-id", o->run_id, "The run (default: every run on the domain)");
  cmd->add_flag("--json", o->json,
                "Print the best.json fields (one object; an array when several runs are found)");
  cmd->add_option("--timeout", o->timeout_s, "Longest wait for the run's status, in seconds")
      ->check(SecondsIn(0.0, 3600.0))
      ->capture_default_str();
  cmd->add_option("--dir", o->dir, "Read DIR/best.json of a finished run instead of DDS");
  cmd->add_option("--weights", o->weights,
                  "With --dir of a multi-objective run: pick the gains from its Pareto front "
                  "(pareto.csv) minimising the weighted sum of the normalised objectives, e.g. "
                  "--weights 0.8,0.2 for (ISE, effort)")
      ->delimiter(',');
  AddDomainOption(*cmd, o->domain);
  AddSecurityOptions(*cmd, o->security, "client-1");
  cmd->callback([&run, o] { run = [o] { return RunBest(*o); }; });
}

}  // namespace dptune::app
