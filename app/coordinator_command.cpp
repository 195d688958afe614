#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/dds_common.hpp"
#include "app/run_common.hpp"
#include "checkpoint.pb.h"
#include "common/dds/config.hpp"
#include "common/files.hpp"
#include "common/logging.hpp"
#include "common/process.hpp"
#include "coordinator/dds/run_claim.hpp"
#include "coordinator/dds_evaluator.hpp"
#include "coordinator/pso/swarm.hpp"
#include "coordinator/pso/swarm_state_proto.hpp"
#include "coordinator/progress.hpp"
#include "coordinator/results/results_dir.hpp"
#include "coordinator/run_status_publisher.hpp"
#include "coordinator/tuning_run.hpp"
#include "report/run_report.hpp"

namespace dptune::app {
namespace {

// Domain-wide Cyclone setting of the coordinator, merged over whatever else is configured.
constexpr const char* kZeroLinger =
    "<CycloneDDS><Domain Id=\"any\"><Internal><WriterLingerDuration>0s</WriterLingerDuration>"
    "</Internal></Domain></CycloneDDS>";

// DIR/dds_stats.json, rewritten after an iteration at most every 0.5 s (so that a coordinator
// killed with -9 leaves counters at most that old, without a file write in every iteration of a
// fast run) and at the end. After --resume it also holds
// "earlier": the counters of the coordinator processes before this one, oldest first, as their
// last dds_stats.json had them.
class DdsStatsFile final : public RunObserver {
 public:
  DdsStatsFile(const std::string& dir, const DdsEvaluator& evaluator, bool resume)
      : path_((std::filesystem::path(dir) / "dds_stats.json").string()), evaluator_(evaluator) {
    if (!resume) return;
    // Counters of the earlier sessions, carried on under "earlier". A file that is not what this
    // class wrote (too large, not a JSON object) is not carried on, and the log says so.
    constexpr std::uintmax_t kMaxBytes = 16u << 20;
    std::error_code error;
    const std::uintmax_t size = std::filesystem::file_size(path_, error);
    if (error) return;  // none yet (the killed session wrote none)
    auto text = size <= kMaxBytes ? ReadFile(path_)
                                  : Expected<std::string>(InvalidArgument("larger than 16 MiB"));
    auto previous = text.ok() ? nlohmann::json::parse(*text, nullptr, false) : nlohmann::json();
    if (!previous.is_object()) {
      spdlog::warn("{}: {}; the counters of earlier sessions are not carried on", path_,
                   text.ok() ? "not a JSON object" : text.status().message());
      return;
    }
    if (previous.contains("earlier") && previous["earlier"].is_array()) {
      earlier_ = previous["earlier"];
    }
    previous.erase("earlier");
    earlier_.push_back(std::move(previous));
  }
  void OnIteration(const IterationReport& report) override {
    const auto now = std::chrono::steady_clock::now();
    if (!report.finished && now - last_write_ < std::chrono::milliseconds(500)) return;
    last_write_ = now;
    Write();
  }
  void Write() {
    if (!std::filesystem::is_directory(std::filesystem::path(path_).parent_path())) return;
    auto j = nlohmann::json::parse(evaluator_.stats().ToJson());
    if (!earlier_.empty()) j["earlier"] = earlier_;
    // Counters, not results: no fsync (a coordinator killed with -9 leaves them in the page
    // cache all the same), so that this per-iteration write does not stall the run.
    if (Status s = WriteFileAtomically(path_, j.dump(2) + "\n", Durability::kProcessCrash);
        !s.ok() && !warned_) {
      spdlog::warn("{}", s.message());
      warned_ = true;
    }
  }

 private:
  std::string path_;
  const DdsEvaluator& evaluator_;
  nlohmann::json earlier_ = nlohmann::json::array();
  bool warned_ = false;
  std::chrono::steady_clock::time_point last_write_{};
};

}  // namespace

void AddSecurityOptions(CLI::App& cmd, SecurityOptions& o, const std::string& default_identity) {
  o.identity = default_identity;
  CLI::Option* dir =
      cmd.add_option("--security", o.dir,
                     "DDS Security: a directory made by scripts/make-pki (CA, identities, signed "
                     "governance and permissions); every participant of the deployment needs it");
  cmd.add_option("--identity", o.identity,
                 "With --security: the identity (DIR/NAME.pem, NAME.key) and its permissions "
                 "grant: coordinator, worker-K (one per worker process), client-K (best/status)")
      ->capture_default_str()
      ->needs(dir);
}

Expected<std::string> SecurityConfigFragment(const SecurityOptions& o) {
  if (o.dir.empty()) return std::string();
  auto files = dds::SecurityFiles::FromDirectory(o.dir, o.identity);
  if (!files.ok()) return files.status();
  return dds::SecurityConfigXml(*files);
}

Expected<dds::Participant> CreateCommandParticipant(int domain, bool coordinator,
                                                    const std::string& explicit_config,
                                                    const SecurityOptions& security) {
  dds::ParticipantOptions options;
  options.domain_id = static_cast<uint32_t>(domain);
  std::string config = explicit_config.empty() ? dds::ConfigFromEnvironment() : explicit_config;
  if (coordinator) config = config.empty() ? kZeroLinger : config + "," + kZeroLinger;
  // Security goes last: Cyclone merges the comma-separated fragments, so CYCLONEDDS_URI (file://
  // URIs or XML) still decides interfaces and discovery.
  auto fragment = SecurityConfigFragment(security);
  if (!fragment.ok()) return fragment.status();
  if (!fragment->empty()) config = config.empty() ? *fragment : config + "," + *fragment;
  options.config = config;
  auto participant = dds::Participant::Create(options);
  if (!participant.ok()) {
    std::string hint;
    if (!security.dir.empty()) {
      hint = " (DDS Security, identity " + security.identity + " of " + security.dir +
             ": is the certificate signed by its ca.pem, does permissions.p7s grant CN=" +
             security.identity + " this domain, and is the plugin library installed? Cyclone's "
             "own message above names the check that failed)";
    }
    return Unavailable("DDS domain " + std::to_string(domain) + ": " +
                       participant.status().message() + hint);
  }
  return participant;
}

Expected<dds::Participant> CreateQueryParticipant(int domain, const SecurityOptions& security) {
  if (!dds::ConfigFromEnvironment().empty()) {
    return CreateCommandParticipant(domain, false, "", security);
  }
  auto participant = CreateCommandParticipant(domain, false, dds::HostQueryConfigXml(), security);
  if (participant.ok()) return participant;
  spdlog::debug("the default interface and loopback: {}; trying loopback alone",
                participant.status().message());
  return CreateCommandParticipant(domain, false, dds::LoopbackConfigXml(), security);
}

int RunCoordinator(const CoordinatorParams& params) {
  const RunCommandOptions& o = params.run;
  // --quiet: no progress, no info lines; warnings and errors still (as `run --in-process`).
  if (o.quiet && spdlog::get_level() < spdlog::level::warn) spdlog::set_level(spdlog::level::warn);
  auto setup = LoadRunSetup(ConfigPathOf(o), o.seed);
  if (!setup.ok()) return Fail(setup.status());
  auto options = MakeTuningRunOptions(o);
  if (!options.ok()) return Fail(options.status());
  if (options->resume) {
    // Checked before anything goes on DDS; RunTuning reads the same file again.
    auto checkpoint = LoadCheckpoint(options->output_dir, *setup);
    if (!checkpoint.ok()) return Fail(checkpoint.status());
    if (options->run_id.empty()) options->run_id = checkpoint->run_id();
    if (options->run_id.empty()) options->run_id = NewRunId();
    if (!checkpoint->run_id().empty() && options->run_id != checkpoint->run_id()) {
      return Fail(InvalidArgument("--run-id " + options->run_id + ": the checkpoint in " +
                                  options->output_dir + " is of run " + checkpoint->run_id() +
                                  " (a resumed run keeps its id; leave --run-id out)"));
    }
  }
  DdsEvaluatorOptions eo;
  eo.run_id = options->run_id;
  eo.min_workers = params.min_workers;
  eo.max_attempts = params.max_attempts;
  eo.task_timeout = std::chrono::milliseconds(static_cast<int64_t>(params.task_timeout_s * 1e3));
  eo.max_batch = params.max_batch;
  eo.stop_requested = params.give_up != nullptr ? params.give_up : &StopRequested();
  if (Status s = eo.Validate(); !s.ok()) return Fail(s);

  auto participant = CreateCommandParticipant(o.domain, true, params.dds_config, params.security);
  if (!participant.ok()) return Fail(participant.status());
  // One live coordinator per run id: looked for before this one's RunSpec would take the
  // workers of another (their RunSpec is replaced by the newest, and withdrawn with it).
  if (params.run_id_check.count() > 0) {
    auto seen = ReadDomain(*participant, std::chrono::duration<double>(params.run_id_check).count(),
                           options->run_id, false);
    if (!seen.ok()) return Fail(seen.status());
    const scheduling::Claimant me{options->run_id, o.domain, ThisHost(),
                                  static_cast<int64_t>(::getpid()),
                                  [](int64_t pid) { return ProcessGone(pid); }};
    if (Status s = scheduling::CheckRunIdFree(seen->runs, me); !s.ok()) return Fail(s);
  }
  auto evaluator = DdsEvaluator::Create(*participant, *setup, eo);
  if (!evaluator.ok()) return Fail(evaluator.status());
  DdsEvaluator& dds_evaluator = **evaluator;
  auto publisher = RunStatusPublisher::Create(*participant, *setup, options->run_id,
                                              options->output_dir,
                                              [&] { return dds_evaluator.workers_alive(); },
                                              [&] { return dds_evaluator.jobs_by_worker(); });
  if (!publisher.ok()) return Fail(publisher.status());
  if (Status s = (*publisher)->PublishStarting(); !s.ok()) return Fail(s);

  TerminalProgressOptions progress_options;
  progress_options.quiet = o.quiet;
  progress_options.workers_label = "workers";
  progress_options.workers_alive = [&] { return dds_evaluator.workers_alive(); };
  TerminalProgress progress(progress_options);
  DdsStatsFile stats_file(options->output_dir, dds_evaluator, options->resume);
  ObserverList observers;
  observers.Add(&progress);
  observers.Add(publisher->get());
  observers.Add(&stats_file);
  spdlog::info("run {}: coordinator on DDS domain {} ({}, {} gains, swarm {}), results in {}",
               options->run_id, o.domain, setup->source, setup->names.size(),
               SwarmLabel(*setup), options->output_dir);
  if (params.private_run) {
    spdlog::info("run {}: private (--private): dptune status and best do not see it",
                 options->run_id);
  } else {
    spdlog::info("run {}: watch it from another shell with `dptune status` or `dptune best "
                 "--run-id {}`{}",
                 options->run_id, options->run_id,
                 o.domain != 0 ? " --domain " + std::to_string(o.domain) : std::string());
  }
  auto result = RunTuning(*setup, dds_evaluator, *options, &observers);
  progress.Finish();

  const DdsStats stats = dds_evaluator.stats();
  stats_file.Write();
  spdlog::info("run {}: {} jobs issued in {} tasks, {} re-issued, {} duplicates, {} late, {} "
               "dropped",
               options->run_id, stats.scheduler.tasks_issued, stats.scheduler.batches_issued,
               stats.scheduler.reissued(), stats.scheduler.duplicates, stats.scheduler.late,
               stats.scheduler.dropped_total());
  if (!result.ok()) {
    const bool interrupted = options->stop_requested != nullptr && options->stop_requested->load();
    if (interrupted) {
      (void)(*publisher)->PublishInterrupted();
    } else {
      (void)(*publisher)->PublishFailed(result.status().message());
    }
    if (interrupted && results::ResultsDir::HasCheckpoint(options->output_dir)) {
      // Stopped by a signal while no worker could take the iteration's tasks: the checkpoint
      // of the last whole iteration stays, and best.json (state and stop_detail
      // interrupted) and report.html are written from it.
      auto written = ConcludeInterruptedRun(*setup, dds_evaluator, *options);
      if (written.ok()) {
        (void)report::WriteReport(options->output_dir);
        spdlog::warn("run {}: interrupted at iteration {}; partial results in {} (resume with "
                     "dptune coordinator --resume {})",
                     options->run_id, written->iterations, options->output_dir,
                     options->output_dir);
      }
    }
    if (interrupted) {
      // Stopped by the user, not failed: the conventional status of the signal (130, 143).
      std::fprintf(stderr, "dptune: %s\n", result.status().message().c_str());
      return InterruptedExitCode();
    }
    return Fail(result.status());
  }
  const bool interrupted = result->stop_detail == "interrupted";
  if (Status s = interrupted ? (*publisher)->PublishInterrupted()
                             : (*publisher)->PublishFinished(*result);
      !s.ok()) {
    spdlog::warn("run {}: RunStatus: {}", options->run_id, s.message());
  }
  // As in process: the results are complete without the report, so a failure is a warning.
  const Status report_status = report::WriteReport(options->output_dir);
  if (!report_status.ok()) {
    spdlog::warn("run {}: report.html not written: {}", result->run_id, report_status.message());
  }
  WarnOfGainsAtBounds(*result);
  if (!o.quiet) {
    PrintRunSummary(*result, options->output_dir);
    if (report_status.ok()) std::printf("report in %s/report.html\n", options->output_dir.c_str());
  }
  return interrupted ? InterruptedExitCode() : 0;
}

void AddCoordinatorCommand(CLI::App& app, Action& run) {
  auto p = std::make_shared<CoordinatorParams>();
  CLI::App* cmd = app.add_subcommand(
      "coordinator",
      "Run the optimisation with the workers on the DDS domain (`dptune worker`): publishes the "
      "run's spec, sends the candidates to the workers in batches, writes the same results directory as "
      "`dptune run --in-process` plus dds_stats.json.");
  AddTuningOptions(*cmd, p->run);
  AddDomainOption(*cmd, p->run.domain);
  cmd->add_option("--min-workers", p->min_workers, "Workers to wait for before the first task")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  cmd->add_option("--max-attempts", p->max_attempts,
                  "Issues of one job (a candidate in one scenario; re-issues included) before the run fails")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--task-timeout", p->task_timeout_s,
                  "Per-task deadline in seconds (0: adaptive, at least 10 s)")
      ->check(SecondsIn(0.0, 86400.0));
  cmd->add_option("--max-batch", p->max_batch,
                  "Most jobs (episodes) per task message; the coordinator sizes each batch from "
                  "the workers' free slots and the episode cost seen (1: no batching). The result "
                  "does not depend on it")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  AddSecurityOptions(*cmd, p->security, "coordinator");
  // `dptune run` (app/run_command.cpp, registered before the DDS commands) gets its DDS-only
  // --security/--identity here, so that a build without DDS has neither.
  for (CLI::App* run_cmd : app.get_subcommands([](CLI::App* c) { return c->get_name() == "run"; })) {
    AddRunSecurityOptions(*run_cmd);
  }
  cmd->callback([&run, p] {
    run = [p] {
      InstallStopSignalHandlers();
      return RunCoordinator(*p);
    };
  });
}

}  // namespace dptune::app
