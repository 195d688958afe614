#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "common/files.hpp"
#include "common/logging.hpp"
#include "config/run_setup.hpp"
#include "coordinator/results/best_record.hpp"
#include "coordinator/scoring.hpp"
#include "report/run_report.hpp"
#include "worker/episode_summary.hpp"
#include "worker/sim/gains.hpp"

namespace dptune::app {
namespace {

struct SimulateOptions {
  std::string config_path;
  std::string controller;
  std::string gains;
  bool json = false;
  std::string output_dir;
  std::string compare_gains;       ///< a second episode with these gain overrides
  std::string compare_controller;  ///< a second episode with this controller
  std::string case_name;           ///< --case: one case of a multi-case config
  std::string best_dir;            ///< --best: the gains of DIR/best.json (and its config)
  double sample_dt_s = 0.2;        ///< --sample-dt: the grid of trajectory*.csv
};

// trajectory.csv on the --sample-dt grid (a multiple of the recorded grid, at least one
// sample): the metrics use the full recorded grid; 1500 s at 0.2 s is ~1.5 MB instead of 27 MB.
sim::Trajectory OnSampleGrid(const sim::Trajectory& tr, double sample_dt_s) {
  if (tr.t.size() < 2) return tr;
  const double recorded = tr.t[1] - tr.t[0];
  const auto every = static_cast<size_t>(std::max(1.0, std::round(sample_dt_s / recorded)));
  return EverySample(tr, every);
}

// "kq1=10,kq2=..." of a run's best.json, exact (the shortest text that reads back the same
// double), for ApplyGainAssignments: `simulate --best DIR` scores exactly the gains run recorded.
Expected<std::string> BestGainsOf(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "best.json").string();
  auto best = results::ReadBestRecord(path);
  if (!best.ok()) return best.status();
  if (best->gains.empty()) return InvalidArgument(path + ": \"gains\" is empty");
  std::string assignments;
  for (const auto& [name, value] : best->gains) {
    assignments += (assignments.empty() ? "" : ",") + name + "=" + ExactNumber(value);
  }
  return assignments;
}

// A multi-case config scored as `run` scores a candidate: per case and the aggregate.
int PrintCases(const SimulateOptions& o, const Scoring& scoring, const std::string& source) {
  const GainSetScore score = ScoreGainSet(scoring);
  std::string objective(ToString(scoring.objectives.front()));
  const std::string aggregation(ToString(scoring.aggregation));
  if (o.json) {
    std::printf("%s\n", GainSetScoreToJson(score, scoring).dump(2).c_str());
    return 0;
  }
  for (char& c : objective) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  std::printf("%s: %zu cases, cost = %s %s over them (as dptune run scores a candidate)\n",
              source.c_str(), score.cases.size(), aggregation.c_str(), objective.c_str());
  for (const CaseScore& c : score.cases) {
    std::printf("  case %-20s %s %.10g  (%s, weight %g)\n", c.name.c_str(), objective.c_str(),
                c.objectives.front(), std::string(sim::ToString(c.summary.result.status)).c_str(),
                c.weight);
  }
  std::printf("%s %s %.10g\n", aggregation.c_str(), objective.c_str(), score.cost());
  std::printf("(--case NAME for one case's step metrics, trajectory and report)\n");
  return 0;
}

// "--gains kq1=5" for a controller without K_q changes nothing: say so (issue 13, item 14).
// `names`: the gains ApplyGainAssignments set.
void WarnOfIneffectiveGains(const std::string& flag, const std::vector<std::string>& names,
                            sim::ControllerKind kind) {
  std::string which;
  for (const std::string& name : names) {
    if (!sim::GainAffects(kind, name)) which += (which.empty() ? "" : ", ") + name;
  }
  if (!which.empty()) {
    spdlog::warn("{} {}: the {} controller has no K_q, so these gains change nothing", flag,
                 which, sim::ToString(kind));
  }
}

bool Comparing(const SimulateOptions& o) {
  return !o.compare_gains.empty() || !o.compare_controller.empty();
}

int RunSimulate(const SimulateOptions& o) {
  // --best DIR without -c: the run's own config, so that the cost is the one the run recorded.
  const std::string config_path =
      !o.config_path.empty() || o.best_dir.empty()
          ? o.config_path
          : (std::filesystem::path(o.best_dir) / "config.textproto").string();
  std::string source;
  auto scoring = LoadScoring(config_path, &source);
  if (!scoring.ok()) return Fail(scoring.status());
  if (Status s = SelectCase(o.case_name, source, *scoring); !s.ok()) return Fail(s);
  std::string best_gains;
  if (!o.best_dir.empty()) {
    auto gains = BestGainsOf(o.best_dir);
    if (!gains.ok()) return Fail(gains.status());
    best_gains = std::move(*gains);
  }
  // --controller, --best and --gains, in that order. Cases differ in scenario and disturbance,
  // never in the controller: the one controller goes to every case.
  sim::ControllerParams controller = scoring->scenarios.front().episode.controller;
  if (o.controller == "original") controller.kind = sim::ControllerKind::kOriginal;
  if (o.controller == "modified") controller.kind = sim::ControllerKind::kModified;
  for (const bool best : {true, false}) {
    const std::string& text = best ? best_gains : o.gains;
    if (text.empty()) continue;
    std::vector<std::string> names;
    if (Status s = ApplyGainAssignments(text, controller.gains, &names); !s.ok()) {
      return Fail(best ? s.WithContext(o.best_dir + "/best.json") : s);
    }
    WarnOfIneffectiveGains(best ? "--best" : "--gains", names, controller.kind);
  }
  if (Status s = ValidateGains(controller, "--gains"); !s.ok()) return Fail(s);
  for (ScenarioSpec& scenario : scoring->scenarios) scenario.episode.controller = controller;
  if (scoring->scenarios.size() > 1) {
    // One report, one trajectory and one comparison are of one episode.
    if (!o.output_dir.empty() || Comparing(o)) {
      return Fail(InvalidArgument(std::string(!o.output_dir.empty() ? "-o" : "--compare") +
                                  ": " + source + " has " +
                                  std::to_string(scoring->scenarios.size()) +
                                  " cases: pick one with --case NAME"));
    }
    return PrintCases(o, *scoring, source);
  }
  sim::EpisodeSpec* spec = &scoring->scenarios.front().episode;
  // The second episode: the first one's spec with the --compare changes applied.
  std::optional<sim::EpisodeSpec> compare_spec;
  if (Comparing(o)) {
    compare_spec = *spec;
    if (o.compare_controller == "original") {
      compare_spec->controller.kind = sim::ControllerKind::kOriginal;
    }
    if (o.compare_controller == "modified") {
      compare_spec->controller.kind = sim::ControllerKind::kModified;
    }
    if (!o.compare_gains.empty()) {
      std::vector<std::string> names;
      if (Status s = ApplyGainAssignments(o.compare_gains, compare_spec->controller.gains, &names);
          !s.ok()) {
        return Fail(s.WithContext("--compare"));
      }
      WarnOfIneffectiveGains("--compare", names, compare_spec->controller.kind);
    }
    if (Status s = ValidateGains(compare_spec->controller, "--compare"); !s.ok()) return Fail(s);
  }
  if (!o.output_dir.empty()) {
    if (Status s = EnsureWritableDirectory(o.output_dir); !s.ok()) return Fail(s);
  }

  const EpisodeSummary summary = SimulateWithMetrics(*spec);
  nlohmann::json json = SummaryToJson(summary);
  std::optional<EpisodeSummary> compare;
  if (compare_spec) {
    compare = SimulateWithMetrics(*compare_spec);
    json["compare"] = SummaryToJson(*compare);
  }
  if (o.json) {
    std::printf("%s\n", json.dump(2).c_str());
  } else {
    std::printf("%s", SummaryToText(summary).c_str());
    if (compare) std::printf("\ncompare:\n%s", SummaryToText(*compare).c_str());
  }
  if (!o.output_dir.empty()) {
    const std::filesystem::path dir(o.output_dir);
    if (Status s = WriteTrajectoryCsv((dir / "trajectory.csv").string(),
                                      OnSampleGrid(summary.result.trajectory, o.sample_dt_s));
        !s.ok()) {
      return Fail(s);
    }
    if (compare) {
      if (Status s = WriteTrajectoryCsv((dir / "trajectory_compare.csv").string(),
                                        OnSampleGrid(compare->result.trajectory, o.sample_dt_s));
          !s.ok()) {
        return Fail(s);
      }
    } else {
      // A directory reused from a comparison must not show the old second episode.
      std::error_code ignored;
      std::filesystem::remove(dir / "trajectory_compare.csv", ignored);
    }
    json["trajectory_units"] = TrajectoryUnitsJson(spec->units);
    if (Status s = WriteFileAtomically((dir / "metrics.json").string(), json.dump(2) + "\n");
        !s.ok()) {
      return Fail(s);
    }
    // The config the episode started from (before --controller, --gains and --compare), for the
    // report's set-point and configuration section.
    if (Status s = WriteFileAtomically((dir / "config.textproto").string(), scoring->config_text);
        !s.ok()) {
      return Fail(s);
    }
    // The episode's results stand without the report: failing to write it is only a warning.
    const Status report_status = report::WriteReport(o.output_dir);
    if (!report_status.ok()) spdlog::warn("report.html not written: {}", report_status.message());
    if (!o.json) {
      std::printf("wrote %s/trajectory.csv%s, metrics.json, config.textproto%s\n",
                  o.output_dir.c_str(), compare ? ", trajectory_compare.csv" : "",
                  report_status.ok() ? " and report.html" : "");
    }
  }
  // An episode that diverged is a valid answer about the gains, not a failure of the command.
  return 0;
}

}  // namespace

void AddSimulateCommand(CLI::App& app, Action& run) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate one closed-loop episode and print its cost and step metrics; a config with cases "
      "is scored over every case as dptune run scores a candidate.");
  cmd->add_option("-c,--config", options->config_path,
                  "Run configuration (protobuf text format); default: the paper's (configs/paper.textproto)");
  cmd->add_option("--controller", options->controller, "Controller: modified or original")
      ->check(CLI::IsMember({"modified", "original"}));
  cmd->add_option("--gains", options->gains,
                  "Gain overrides, e.g. kq1=10,kq2=10,kq3=4.125 (names kq1..kq3, kp1..kp3, "
                  "ki1..ki3, c1..c3)");
  cmd->add_flag("--json", options->json, "Print one JSON object instead of the text summary");
  cmd->add_option("-o,--output", options->output_dir,
                  "Write trajectory.csv, metrics.json and report.html into this directory");
  cmd->add_option("--compare", options->compare_gains,
                  "Also simulate a second gain set (overrides on top of the first, e.g. "
                  "kq1=10,kq2=10,kq3=4) and report both; metrics.json gets a \"compare\" object");
  cmd->add_option("--compare-controller", options->compare_controller,
                  "Also simulate the same gains with this controller (modified or original) and "
                  "report both")
      ->check(CLI::IsMember({"modified", "original"}));
  cmd->add_option("--sample-dt", options->sample_dt_s,
                  "Time step of trajectory*.csv in seconds, a multiple of the recorded 0.01 s "
                  "(the metrics always use the full grid)")
      ->check(SecondsIn(0.01, 3600.0))
      ->capture_default_str();
  cmd->add_option("--case", options->case_name,
                  "Simulate only this case of a config with cases (its trajectory, metrics and "
                  "report); without it every case is scored and the aggregate printed");
  cmd->add_option("--best", options->best_dir,
                  "Start from the gains of DIR/best.json (a run's results directory); without -c "
                  "also its config, DIR/config.textproto");
  cmd->callback([&run, options] { run = [options] { return RunSimulate(*options); }; });
}

}  // namespace dptune::app
