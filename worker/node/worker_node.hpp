#pragma once
/// The worker node (docs/dds.md): serves every run on its DDS domain. It announces itself on
/// WorkerStatus (rewritten every ~0.5 s, liveliness lease 1 s), reads each run's RunSpec
/// (transient-local, so a worker that joins late gets it), takes the Tasks of its own partition
/// (dptune.worker.<name>), runs their jobs on its episode pool and answers each Task with one
/// Result in the run's partition (dptune.run.<run id>). Wiring and the wait loop only; every
/// sample is decoded by its codec (common/dds/messages/).
///
/// Leaving (stop_requested): the status turns LEAVING so that the coordinator sends no more, the
/// jobs in hand (and any already on the wire) are finished and answered, then the status
/// instance is disposed: whatever the coordinator still misses is re-issued elsewhere.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "common/dds/participant.hpp"
#include "common/status.hpp"
#include "worker/candidate.hpp"

namespace dptune {

/// What runs one job: the real episode (EvaluateCandidate) unless a benchmark injects another
/// (`dptune worker --fake-episode-us N`). Called on the pool's threads; must be thread-safe.
using EpisodeFunction = std::function<EpisodeOutcome(
    const sim::EpisodeSpec& spec, std::span<const std::string> names, std::span<const double> gains,
    const CostBound& bound)>;

struct WorkerNodeOptions {
  /// Episode threads.
  int threads = 1;
  /// Jobs it accepts in hand (queued + running); 0: 16 x max(threads, 64), room for sixteen full
  /// batches (the coordinator decides how much of it to use: docs/dds.md, "Batching").
  int slots = 0;
  /// Worker id and partition suffix; empty: "<hostname>-<pid>".
  std::string name;
  /// Non-empty: serve only this run; the RunSpecs of other runs are ignored, so their coordinators
  /// never see this worker ready (`dptune run`'s own workers, `dptune worker --run-id`).
  std::string run_id;
  /// Empty: EvaluateCandidate.
  EpisodeFunction episode;
  /// WorkerStatus rewrite period (lease/2: a resumed SIGSTOPped worker becomes alive again).
  std::chrono::milliseconds status_period{500};
  /// Set (by a signal handler) to leave cleanly.
  const std::atomic<bool>* stop_requested = nullptr;

  /// Names the field and the rule it breaks.
  Status Validate() const;
};

/// What a worker did, for its closing log line and tests.
struct WorkerNodeStats {
  int64_t jobs_done = 0;
  int64_t jobs_failed = 0;     ///< answered with RESULT_ERROR (bad spec, bad task)
  int64_t tasks_dropped = 0;   ///< not for this worker, or its run has no writer
  int64_t jobs_stale = 0;      ///< of a coordinator that a newer one of the run replaced
  int64_t specs_loaded = 0;
  int64_t specs_rejected = 0;  ///< failed validation: their tasks get RESULT_ERROR
};

class WorkerNode {
 public:
  /// participant must outlive the node. Fails on invalid options or a DDS error.
  static Expected<std::unique_ptr<WorkerNode>> Create(const dds::Participant& participant,
                                                      WorkerNodeOptions options);
  ~WorkerNode();

  /// Serves until stop_requested, then leaves cleanly. An error Status on a DDS failure.
  Status Run();

  const std::string& name() const;
  WorkerNodeStats stats() const;

  struct Impl;

 private:
  explicit WorkerNode(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// "<hostname>-<pid>", shortened to fit a worker id.
std::string DefaultWorkerName();

}  // namespace dptune
