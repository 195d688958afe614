#pragma once
/// Real processes and the files they leave, for the tests that start `dptune` (or another program)
/// as a user would: a started process with its output in files, the result files read back, and
/// the one bit-for-bit comparison of two runs' results.

#include <sys/types.h>

#include <chrono>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dptune::testing {

using Clock = std::chrono::steady_clock;

/// Generous bound for a whole run on a loaded 2-core machine; three times that under a sanitizer
/// (ASan/TSan episodes are 5-15x slower: a 200-iteration run on one worker took > 120 s under
/// ASan on a loaded machine). A bound, never a measurement: a passing run takes a fraction.
#if defined(DPTUNE_SANITIZED)  // set by CMake for -DDPTUNE_SANITIZE builds (g++ or clang)
inline constexpr std::chrono::seconds kRunPatience{360};
#else
inline constexpr std::chrono::seconds kRunPatience{120};
#endif

/// The running test's name (its part after the suite's dot).
std::string CurrentTestName();

/// A file's bytes ("" when it cannot be read).
std::string Slurp(const std::string& path);
/// A JSON file (a discarded value when it is missing or not JSON).
nlohmann::json ReadJson(const std::string& path);
/// A CSV file's rows, header included, split at every comma (the results files quote nothing).
std::vector<std::vector<std::string>> ReadCsv(const std::string& path);
/// The index of the column named `name` in a CSV header row (the row's size if there is none).
size_t ColumnOf(const std::vector<std::string>& header, const std::string& name);

/// Iterations recorded so far in dir/history.csv.
int IterationsDone(const std::string& dir);
/// The workers named in dir/evaluations.csv (its last column).
std::set<std::string> WorkersInEvaluations(const std::string& dir);
/// The iteration count of dir's checkpoint (the `iteration:` field of its swarm), -1 without one.
int CheckpointIterations(const std::string& dir);

/// Runs a shell command; its exit code (-1 when it did not exit normally).
int Shell(const std::string& command);

/// `dptune` (the binary under test) followed by `args`: the argv of a Process.
std::vector<std::string> DptuneArgv(const std::vector<std::string>& args);

/// A started process (argv[0] is the program, looked up on PATH) with stdout and stderr in
/// <log_prefix>.out and .err; SIGKILLed and reaped if still running when destroyed.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log_prefix);
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  /// The child's pid; -1 when it could not be started.
  pid_t pid() const { return pid_; }
  void Signal(int sig) const;
  bool Running();
  /// Exit code (128 + signal when killed), or -1 when still running after patience.
  int Wait(std::chrono::milliseconds patience);
  /// SIGKILL and reap: the process is certainly gone when this returns.
  int Kill9();
  std::string Err() const { return Slurp(log_prefix_ + ".err"); }
  std::string Out() const { return Slurp(log_prefix_ + ".out"); }

 private:
  std::string log_prefix_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

/// Waits until dir/history.csv has n iterations (false: the patience ran out or the process
/// ended first).
bool WaitForIterations(const std::string& dir, int n, Process& coordinator,
                       std::chrono::milliseconds patience = kRunPatience);

/// Two runs' results are the same bit for bit: best.json's cost, gains, iterations, evaluations,
/// cache hits, stop reason and seed (and `state: finished` for the first), history.csv without its
/// elapsed_s column, evaluations.csv without its worker column (who ran what may differ).
void ExpectSameResult(const std::string& dir, const std::string& reference_dir);

}  // namespace dptune::testing
