#pragma once
/// The Evaluator over DDS (docs/dds.md): one batch of jobs = one PSO generation, sent in Tasks to
/// the workers that announce themselves on WorkerStatus, answered by Results in the run's
/// partition. This class is wiring and the wait loop only: the decisions are the WorkerRegistry's
/// (who is ready) and the TaskScheduler's (what goes where, re-issue, which answer wins), both
/// pure (coordinator/dds/); every sample is decoded by its codec (common/dds/messages/).
///
/// Protocol 2, in short:
///   RunSpec      (default partition, transient-local): run id -> serialised pb::RunConfig, hash,
///                the session (a random id of this coordinator process)
///   Task         (partition dptune.worker.<id>, one writer per worker, KEEP_LAST): 1..64 jobs
///   Result       (partition dptune.run.<run id>): every job of a Task, costs as IEEE doubles
///   WorkerStatus (default partition, liveliness lease 1 s): threads, slots, busy, state, and the
///                sessions the worker's two paths have matched (the handshake)

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/dds/messages/run_status.hpp"
#include "common/dds/participant.hpp"
#include "common/status.hpp"
#include "coordinator/dds/task_scheduler.hpp"
#include "coordinator/evaluator.hpp"
#include "config/run_setup.hpp"

namespace dptune {

struct DdsEvaluatorOptions {
  std::string run_id;
  /// Workers (ready: the handshake of both paths complete) to wait for before the first task.
  int min_workers = 1;
  /// Issues of one job (first issue included) before the run fails with that job's error.
  int max_attempts = 5;
  /// Per-task deadline: fixed when > 0, otherwise adaptive (TaskScheduler::Options).
  std::chrono::milliseconds task_timeout{0};
  /// Most jobs per Task (1..64): batching off with 1. The result does not depend on it.
  int max_batch = 64;
  /// While no worker can take a task, a log line this often.
  std::chrono::milliseconds idle_log_interval{3000};
  /// While no worker takes this session's tasks, the RunSpec is written again this often (a
  /// second coordinator of the run id may have withdrawn it from the workers).
  std::chrono::milliseconds reannounce_interval{2000};
  /// Stop waiting for workers (Evaluate fails with "interrupted") when this becomes true.
  const std::atomic<bool>* stop_requested = nullptr;

  Status Validate() const;
};

/// Counters of one coordinator session, written to dds_stats.json by the coordinator.
struct DdsStats {
  uint64_t session = 0;
  scheduling::SchedulerStats scheduler;
  int64_t workers_seen = 0;
  int64_t workers_lost = 0;      ///< workers lost with work in hand, or without leaving first
  int64_t worker_status_dropped = 0;  ///< WorkerStatus samples its codec refused
  double mean_job_s = 0;         ///< the running mean of a job's time on its worker
  double job_time_dispersion = 0;  ///< its running mean absolute deviation / the mean

  /// As JSON text (docs/dds.md, "Counters", has every key and the invariants between them).
  std::string ToJson() const;
};

class DdsEvaluator final : public Evaluator {
 public:
  /// Creates the topics, readers and writers and publishes the RunSpec. participant must outlive
  /// the evaluator. Fails on an invalid run id, a config too large for a RunSpec, more gains than
  /// a Task carries, or a DDS error.
  static Expected<std::unique_ptr<DdsEvaluator>> Create(const dds::Participant& participant,
                                                        const RunSetup& setup,
                                                        DdsEvaluatorOptions options);
  ~DdsEvaluator() override;

  Expected<std::vector<EpisodeOutcome>> Evaluate(
      std::span<const EvaluationJob> jobs) override;
  std::string Describe() const override;

  /// Ready workers as of the last Evaluate.
  int workers_alive() const;
  /// Each worker's accepted results in this session, most first (on the run's thread only, like
  /// workers_alive).
  std::vector<messages::WorkerJobs> jobs_by_worker() const;
  DdsStats stats() const;

  struct Impl;

 private:
  explicit DdsEvaluator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dptune
