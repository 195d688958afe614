#include "app/run_common.hpp"

#include <charconv>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "app/commands.hpp"
#include "common/logging.hpp"
#include "common/run_id.hpp"
#include "coordinator/results/results_dir.hpp"

namespace dptune::app {
namespace {

std::atomic<bool> g_stop_requested{false};
std::atomic<int> g_stop_signal{0};  // the first stop signal

void OnStopSignal(int signal) {
  int none = 0;
  g_stop_signal.compare_exchange_strong(none, signal);
  if (g_stop_requested.exchange(true)) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

}  // namespace

void AddTuningOptions(CLI::App& cmd, RunCommandOptions& o) {
  cmd.add_option("-c,--config", o.config_path,
                 "Run configuration (protobuf text format); default: the paper's "
                 "(configs/paper.textproto)");
  // A decimal 0..2^64-1, exactly: CLI11 would wrap "-1" to 2^64-1.
  cmd.add_option_function<std::string>(
         "--seed",
         [&o](const std::string& text) {
           uint64_t value = 0;
           const char* end = text.data() + text.size();
           const auto [ptr, ec] = std::from_chars(text.data(), end, value);
           if (text.empty() || ec != std::errc() || ptr != end) {
             throw CLI::ValidationError("--seed", "'" + text +
                                                      "': must be a whole number from 0 to "
                                                      "18446744073709551615");
           }
           o.seed = value;
         },
         "Seed of the swarm's random engine, 0 to 2^64-1 (overrides optimizer.seed)")
      ->type_name("UINT64");
  cmd.add_option("-o,--output", o.output_dir, "Results directory (default: results/<run-id>)");
  cmd.add_option("--run-id", o.run_id, "Run id (default: UTC time stamp and 4 random hex digits)");
  cmd.add_option("--resume", o.resume_dir,
                 "Continue the interrupted run in this results directory from its "
                 "checkpoint.textproto (with its own config.textproto unless -c is given)")
      ->check(CLI::ExistingDirectory);
  CLI::Option* resume_existing = cmd.add_flag(
      "--resume-existing", o.resume_existing,
      "With -o DIR: continue the run in DIR when it holds a checkpoint, otherwise start it there "
      "(for containers and pods that are restarted)");
  resume_existing->needs(cmd.get_option("-o"))->excludes(cmd.get_option("--resume"));
  // After parsing, before the command runs: --resume-existing becomes --resume DIR when DIR
  // holds a checkpoint.
  cmd.parse_complete_callback([&o] {
    if (o.resume_existing && results::ResultsDir::HasCheckpoint(o.output_dir)) {
      o.resume_dir = o.output_dir;
    }
  });
  cmd.add_flag("-q,--quiet", o.quiet, "No progress lines (warnings and errors are still shown)");
  cmd.add_flag("--force", o.force,
               "Write into an -o directory that already holds another run's results");
}

void AddDomainOption(CLI::App& cmd, int& domain) {
  cmd.add_option("--domain", domain, "DDS domain id (CYCLONEDDS_URI is honoured)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
}

std::string ConfigPathOf(const RunCommandOptions& o) {
  if (!o.config_path.empty() || o.resume_dir.empty()) return o.config_path;
  return (std::filesystem::path(o.resume_dir) / "config.textproto").string();
}

Expected<TuningRunOptions> MakeTuningRunOptions(const RunCommandOptions& o) {
  TuningRunOptions options;
  options.stop_requested = &g_stop_requested;
  if (!o.run_id.empty()) {
    if (Status s = CheckRunId(o.run_id); !s.ok()) return s;
  }
  if (!o.resume_dir.empty()) {
    if (!o.output_dir.empty() && o.output_dir != o.resume_dir) {
      return InvalidArgument("--resume " + o.resume_dir + " and -o " + o.output_dir +
                             ": a resumed run writes into the directory it resumes");
    }
    options.resume = true;
    options.output_dir = o.resume_dir;
    options.run_id = o.run_id;
    return options;
  }
  options.run_id = o.run_id.empty() ? NewRunId() : o.run_id;
  options.output_dir =
      o.output_dir.empty() ? (std::filesystem::path("results") / options.run_id).string()
                           : o.output_dir;
  // A directory holding a run's results is continued by --resume only; anything else would
  // overwrite them (or mix two runs' rows), so it takes --force.
  if (const char* file = RunResultsFileIn(options.output_dir); file != nullptr && !o.force) {
    return InvalidArgument("-o " + options.output_dir + ": holds the results of a run (" + file +
                           "); continue it with --resume " + options.output_dir +
                           ", or overwrite it with --force");
  }
  return options;
}

int DefaultThreads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

void InstallStopSignalHandlers() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
}

const std::atomic<bool>& StopRequested() { return g_stop_requested; }

int InterruptedExitCode() {
  const int signal = g_stop_signal.load();
  return 128 + (signal != 0 ? signal : SIGINT);
}

void PrintRunSummary(const TuningResult& r, const std::string& output_dir) {
  // The counters of the README ("Counters"), each counted once.
  std::printf("run %s: %s after %d iterations, %lld candidate evaluations, %lld episodes "
              "(%lld from the cache, %lld simulated), %.2f s\n",
              r.run_id.c_str(),
              r.stop_detail.empty() ? std::string(pso::ToString(r.stop_reason)).c_str()
                                    : r.stop_detail.c_str(),
              r.iterations, static_cast<long long>(r.evaluations),
              static_cast<long long>(r.episodes), static_cast<long long>(r.cache_hits),
              static_cast<long long>(r.episodes - r.cache_hits), r.elapsed_s);
  std::printf("%s %.10g with", r.CostLabel().c_str(), r.best_cost);
  for (size_t i = 0; i < r.names.size() && i < r.best_position.size(); ++i) {
    std::printf(" %s=%.10g", r.names[i].c_str(), r.best_position[i]);
  }
  if (r.front_size > 0) {
    // The pick is one member of the front; the progress line showed the front's lowest value.
    std::printf("\nPareto front of %d member(s), lowest %s on it %.10g (pareto.csv; pick another "
                "with dptune best --dir %s --weights ...)",
                r.front_size, r.objective.c_str(),
                r.front_lowest_first, output_dir.c_str());
  }
  std::printf("\nresults in %s\n", output_dir.c_str());
}

void WarnOfGainsAtBounds(const TuningResult& r) {
  const std::string advice = AtBoundsAdvice(r.at_bounds);
  if (!advice.empty()) spdlog::warn("run {}: {}", r.run_id, advice);
}

}  // namespace dptune::app
