#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <google/protobuf/text_format.h>

#include "app/commands.hpp"
#include "common/config.hpp"
#include "common/files.hpp"
#include "common/logging.hpp"
#include "coordinator/report/run_report.hpp"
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
};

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
  const std::string source = o.config_path.empty() ? "configs/paper.textproto" : o.config_path;
  auto config = o.config_path.empty() ? Expected<pb::RunConfig>(PaperConfig())
                                      : LoadConfigFile(o.config_path);
  if (!config.ok()) return Fail(config.status());
  auto spec = ToEpisodeSpec(*config, source);
  if (!spec.ok()) return Fail(spec.status());
  if (o.controller == "original") spec->controller.kind = sim::ControllerKind::kOriginal;
  if (o.controller == "modified") spec->controller.kind = sim::ControllerKind::kModified;
  if (!o.gains.empty()) {
    std::vector<std::string> names;
    if (Status s = ApplyGainAssignments(o.gains, spec->controller.gains, &names); !s.ok()) {
      return Fail(s);
    }
    WarnOfIneffectiveGains("--gains", names, spec->controller.kind);
  }
  if (Status s = ValidateGains(spec->controller, "--gains"); !s.ok()) return Fail(s);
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
    if (Status s = WriteTrajectoryCsv((dir / "trajectory.csv").string(), summary.result.trajectory);
        !s.ok()) {
      return Fail(s);
    }
    if (compare) {
      if (Status s = WriteTrajectoryCsv((dir / "trajectory_compare.csv").string(),
                                        compare->result.trajectory);
          !s.ok()) {
        return Fail(s);
      }
    } else {
      // A directory reused from a comparison must not show the old second episode.
      std::error_code ignored;
      std::filesystem::remove(dir / "trajectory_compare.csv", ignored);
    }
    if (Status s = WriteFileAtomically((dir / "metrics.json").string(), json.dump(2) + "\n");
        !s.ok()) {
      return Fail(s);
    }
    // The config the episode started from (before --controller, --gains and --compare), for the
    // report's set-point and configuration section.
    std::string config_text;
    google::protobuf::TextFormat::PrintToString(*config, &config_text);
    if (Status s = WriteFileAtomically((dir / "config.textproto").string(), config_text);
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
      "simulate", "Simulate one closed-loop episode and print its cost and step metrics.");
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
  cmd->callback([&run, options] { run = [options] { return RunSimulate(*options); }; });
}

}  // namespace dptune::app
