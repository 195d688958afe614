#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "app/commands.hpp"
#include "app/run_common.hpp"
#include "common/logging.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/progress.hpp"
#include "report/run_report.hpp"
#include "coordinator/tuning_run.hpp"

namespace dptune::app {
namespace {

int RunInProcess(const RunCommandOptions& o) {
  // --quiet: no progress, summary or info lines; warnings and errors are still shown (issue 12).
  if (o.quiet && spdlog::get_level() < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
  auto setup = LoadRunSetup(ConfigPathOf(o), o.seed);
  if (!setup.ok()) return Fail(setup.status());
  const int threads = o.threads > 0 ? o.threads : DefaultThreads();
  auto options = MakeTuningRunOptions(o);
  if (!options.ok()) return Fail(options.status());
  LocalEvaluator local(setup->ScenarioEpisodes(), setup->names, threads);
  TerminalProgressOptions progress_options;
  progress_options.quiet = o.quiet;
  progress_options.workers_label = "threads";
  progress_options.workers = threads;
  TerminalProgress progress(progress_options);
  InstallStopSignalHandlers();
  // A resumed run learns its id from the checkpoint (RunTuning logs it with "resuming").
  spdlog::info("run {}: {} on {} ({} gains, swarm {}), results in {}",
               options->run_id.empty() ? std::string("(resumed)") : options->run_id,
               local.Describe(), setup->source, setup->names.size(), SwarmLabel(*setup),
               options->output_dir);
  auto result = RunTuning(*setup, local, *options, &progress);
  progress.Finish();
  if (!result.ok()) return Fail(result.status());
  // The run's results are complete without the report: a report that cannot be written is a
  // warning, not a failed run.
  const Status report_status = report::WriteReport(options->output_dir);
  if (!report_status.ok()) {
    spdlog::warn("run {}: report.html not written: {}", result->run_id, report_status.message());
  }
  WarnOfGainsAtBounds(*result);
  if (!o.quiet) {
    PrintRunSummary(*result, options->output_dir);
    if (report_status.ok()) std::printf("report in %s/report.html\n", options->output_dir.c_str());
  }
  return result->stop_detail == "interrupted" ? InterruptedExitCode() : 0;
}

}  // namespace

void AddRunCommand(CLI::App& app, Action& run) {
  auto o = std::make_shared<RunCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Tune the controller gains: a coordinator and N local worker processes over DDS (default), "
      "or all in this process with --in-process. Without -c, reproduces the paper's tuning.");
  AddTuningOptions(*cmd, *o);
  CLI::Option* in_process = cmd->add_flag("--in-process", o->in_process,
                                          "Evaluate episodes on threads of this process (no DDS)");
  // Flags of the other mode are refused, not ignored (issue 13, item 15).
  cmd->add_option("--threads", o->threads,
                  "Episode threads for --in-process (default: number of cores)")
      ->check(CLI::Range(1, 1024))
      ->needs(in_process);
  cmd->add_option("-w,--workers", o->workers,
                  "Local worker processes for the DDS run (default: number of cores)")
      ->check(CLI::Range(1, 256))
      ->excludes(in_process);
  cmd->add_flag("--private", o->private_run,
                "Keep the DDS run to itself: a discovery tag of its own, so that dptune status and "
                "best do not see it (by default they do, on this host)")
      ->excludes(in_process);
  AddDomainOption(*cmd, o->domain);
  cmd->get_option("--domain")->excludes(in_process);
  cmd->callback([&run, o] {
    run = [o] { return o->in_process ? RunInProcess(*o) : RunWithLocalWorkers(*o); };
  });
}

}  // namespace dptune::app
