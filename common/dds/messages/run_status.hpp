#pragma once
/// RunStatus (coordinator -> everyone, transient-local keep-last 1): a run's progress and best,
/// what `dptune best` and `dptune status` read.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/dds/messages/wire.hpp"
#include "common/status.hpp"

namespace dptune::messages {

enum class RunState { kStarting, kRunning, kFinished, kFailed, kInterrupted };

/// "starting", "running", "finished", "failed", "interrupted".
std::string_view ToString(RunState state);

/// A worker's share of a run: the jobs whose first valid answer came from it.
struct WorkerJobs {
  std::string worker_id;
  uint64_t jobs_done = 0;

  bool operator==(const WorkerJobs&) const = default;
};

struct RunStatusMessage {
  struct Key {
    std::string run_id;
  };
  std::string run_id;
  uint32_t protocol = 0;
  uint64_t spec_hash = 0;
  uint32_t iteration = 0;
  uint32_t max_iterations = 0;
  uint64_t evaluations = 0;  ///< candidate evaluations (cache hits included)
  uint64_t episodes = 0;     ///< one per (candidate, scenario)
  uint64_t cache_hits = 0;   ///< episodes answered by the cache
  double best_cost = 0;      ///< +inf before the first result
  std::vector<double> best_gains;
  std::vector<std::string> gain_names;  ///< as many as best_gains, or best_gains empty
  RunState state = RunState::kStarting;
  std::string stop_reason;
  uint32_t workers_alive = 0;
  double elapsed_s = 0;
  int64_t updated_unix_ms = 0;
  uint64_t seed = 0;
  std::string host;
  int32_t pid = 0;
  std::string results_dir;
  /// The workers that answered this coordinator session's jobs, most first, at most
  /// kMaxRunWorkers (Encode keeps the first kMaxRunWorkers).
  std::vector<WorkerJobs> workers;
};

/// Strings longer than their bound are refused, except stop_reason and results_dir, which are
/// cut (they are for people to read).
Status Encode(const RunStatusMessage& m, dptune_v2_RunStatus& out);
Status EncodeKey(const RunStatusMessage::Key& key, dptune_v2_RunStatus& out);
/// Checks every field: strings bounded, the run id not empty, best_gains within kMaxGains and as
/// many names (or no gains yet), a state in the enum (read as its integer), worker ids not empty
/// and within kMaxId.
Expected<RunStatusMessage> Decode(const dptune_v2_RunStatus& s);
RunStatusMessage::Key DecodeKey(const dptune_v2_RunStatus& s);

template <>
struct Wire<RunStatusMessage> {
  using Type = dptune_v2_RunStatus;
};
using RunStatusWriter = MessageWriter<RunStatusMessage>;
using RunStatusReader = MessageReader<RunStatusMessage>;

}  // namespace dptune::messages
