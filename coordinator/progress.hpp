#pragma once
/// Live progress of a tuning run on stderr.
///
/// On a terminal: one status line (iteration / max, best cost, evaluations/s, workers alive,
/// elapsed, ETA) rewritten in place with '\r' and finished with a newline when the run ends; on
/// stderr it is a LiveLine, so log lines never land on it. Otherwise (a pipe, a log file,
/// TERM=dumb): a plain line with the ETA for the first iteration, then every few seconds.

#include <cstdio>
#include <functional>
#include <optional>
#include <string>

#include "coordinator/tuning_run.hpp"

namespace dptune {

struct TerminalProgressOptions {
  /// Print nothing at all.
  bool quiet = false;
  /// Where to write; stderr by default.
  std::FILE* out = stderr;
  /// nullopt: ask isatty(out) and TERM.
  std::optional<bool> terminal;
  /// What the worker count is called: "threads" in process, "workers" over DDS.
  std::string workers_label = "threads";
  /// Workers alive now (called once per line); unset: `workers` below.
  std::function<int()> workers_alive;
  int workers = 0;
  /// Redraw the live line at most this often [s] (the last line is always drawn).
  double min_redraw_interval_s = 0.1;
  /// Not a terminal: a plain line for the first iteration, then at most one this often [s].
  double min_plain_interval_s = 5.0;
  /// Width of the live line; 0: the terminal's width (80 if unknown).
  int columns = 0;
};

class TerminalProgress final : public RunObserver {
 public:
  explicit TerminalProgress(TerminalProgressOptions options);
  ~TerminalProgress() override;

  void OnIteration(const IterationReport& report) override;

  /// Ends a live line that is still open (so that a message printed next starts on a new line).
  void Finish();

  bool terminal() const { return terminal_; }

  /// The status line for `report` (no '\r', no newline).
  std::string StatusLine(const IterationReport& report);

  /// Seconds left, from the pace of the iterations seen so far, if max_iterations were reached
  /// (an upper bound: a stall or tolerance rule may stop the run sooner); nullopt before the pace
  /// is known.
  std::optional<double> EtaSeconds(const IterationReport& report) const;

 private:
  int WorkersAlive() const;

  TerminalProgressOptions options_;
  bool terminal_ = false;
  bool line_open_ = false;
  std::optional<int> first_iteration_;  ///< first iteration seen in this process (resume)
  double first_elapsed_s_ = 0.0;
  double last_draw_s_ = -1e300;
  double last_rate_ = 0.0;
  int plain_lines_ = 0;
};

/// "1.2 s", "3 min 05 s", "2 h 07 min".
std::string FormatDuration(double seconds);

}  // namespace dptune
