#pragma once
/// Options and helpers shared by `dptune run` and `dptune coordinator`.

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "coordinator/tuning_run.hpp"

namespace dptune::app {

struct RunCommandOptions {
  std::string config_path;
  std::optional<uint64_t> seed;
  bool force = false;  ///< --force: -o may hold another run's results
  std::string output_dir;
  std::string run_id;
  std::string resume_dir;
  bool quiet = false;
  bool in_process = false;
  int threads = 0;
  int workers = 0;
  int domain = 0;
  bool private_run = false;  ///< `run --private`: a discovery tag of its own
  bool resume_existing = false;  ///< --resume-existing: -o DIR with a checkpoint is resumed
};

/// --domain D (0..232).
void AddDomainOption(CLI::App& cmd, int& domain);

/// -c, --seed, -o, --run-id, --resume, --quiet (--domain: AddDomainOption).
void AddTuningOptions(CLI::App& cmd, RunCommandOptions& o);

/// The configuration a command loads: -c; without it, for --resume DIR the run's own
/// DIR/config.textproto (seed applied); otherwise "" (the paper's, embedded).
std::string ConfigPathOf(const RunCommandOptions& o);

/// Run id, output directory (default results/<run-id>), resume, stop flag.
Expected<TuningRunOptions> MakeTuningRunOptions(const RunCommandOptions& o);

int DefaultThreads();

/// SIGINT/SIGTERM ask the run to stop after the current iteration (a second signal kills).
void InstallStopSignalHandlers();
const std::atomic<bool>& StopRequested();
/// The exit status of a run that a stop signal ended (after its final checkpoint and partial
/// results): 128 + the signal, 130 for SIGINT and 143 for SIGTERM, as shells report them.
int InterruptedExitCode();

/// The closing lines on stdout: best cost, gains, stop reason, where the results are.
void PrintRunSummary(const TuningResult& result, const std::string& output_dir);

/// A warning (shown with -q too) when gains of the best lie on a search bound (issue 13, item 7).
void WarnOfGainsAtBounds(const TuningResult& result);

/// `dptune run` without --in-process (coordinator + local workers over DDS).
int RunWithLocalWorkers(const RunCommandOptions& o);

}  // namespace dptune::app
