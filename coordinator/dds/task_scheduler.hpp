#pragma once
/// Which job goes to which worker, in which batch, until when; what is re-issued; which result
/// wins (docs/dds.md, "Scheduling" and "Batching"). Pure: no DDS and no clock of its own. The DDS
/// evaluator gives it the workers the registry made ready, a generation of jobs (one PSO
/// iteration), the decoded Results it takes and the current time; it returns the Tasks to send
/// (through the send function it is given), the drops to count and the results.
///
/// A job is one episode: a candidate in one scenario. Jobs travel in Tasks of 1..max_batch jobs;
/// the first valid answer of a job wins, later ones are duplicates; answers to jobs of an earlier
/// generation are late. A task is open (holds its worker's capacity) until it is answered (a
/// Result with at least one valid entry for it), its deadline passes or its worker is lost; its
/// jobs that are not done are then re-issued (attempt + 1), each at most max_attempts times.

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/dds/messages/result.hpp"
#include "common/dds/messages/task.hpp"
#include "common/status.hpp"
#include "worker/candidate.hpp"

namespace dptune::scheduling {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;

/// One episode to run.
struct JobSpec {
  std::vector<double> values;  ///< the candidate's gains, in search-space order
  uint32_t scenario = 0;
  double cost_bound = std::numeric_limits<double>::infinity();
  /// The integral cost_bound applies to (a pruned answer must have reached the bound on it).
  sim::CostIntegral bound_on = sim::CostIntegral::kSquaredError;
};

/// Counters of one coordinator session (dds_stats.json). Invariants (tests assert them):
///   tasks_issued == first_issues + reissued_lost + reissued_deadline + reissued_error
///   answered == results_accepted + duplicates + late + error_answers + dropped_total()
struct SchedulerStats {
  int64_t batches_issued = 0;     ///< Task messages written
  int64_t one_round_dispatches = 0;  ///< dispatches that sent each worker its whole share at once
  int64_t tasks_issued = 0;       ///< job attempts written (re-issues included)
  int64_t first_issues = 0;       ///< jobs written for the first time
  int64_t reissued_lost = 0;      ///< re-issues because the worker was lost
  int64_t reissued_deadline = 0;  ///< re-issues because its task passed its deadline
  int64_t reissued_error = 0;     ///< re-issues after RESULT_ERROR (or a job left unanswered)
  int64_t write_errors = 0;       ///< Task writes that failed (their jobs went back to the queue)
  int64_t results_received = 0;   ///< Result messages
  int64_t answered = 0;           ///< job entries in them
  int64_t results_accepted = 0;   ///< the first valid answer of a job
  int64_t duplicates = 0;         ///< valid answers of a job already answered
  int64_t late = 0;               ///< answers of jobs of an earlier generation
  int64_t error_answers = 0;      ///< RESULT_ERROR answers
  /// Job entries of dropped answers, by reason (foreign_run, spec_hash, session, unknown_task,
  /// worker, attempt, gains_mismatch, status, cost, malformed).
  std::map<std::string, int64_t> dropped;
  /// results_accepted by the worker that answered first (their sum is results_accepted).
  std::map<std::string, int64_t> accepted_by_worker;

  int64_t dropped_total() const;
  int64_t reissued() const { return reissued_lost + reissued_deadline + reissued_error; }
};

/// A dropped answer, for the log.
struct Drop {
  std::string reason;  ///< a key of SchedulerStats::dropped
  std::string worker;
  std::string detail;
};

/// A task whose deadline passed, for the log.
struct Expiry {
  uint64_t task_id = 0;
  std::string worker;
  size_t jobs = 0;
};

class TaskScheduler {
 public:
  struct Identity {
    std::string run_id;
    uint64_t spec_hash = 0;
    uint64_t session = 0;
    uint32_t dimension = 0;  ///< gains per job
  };
  struct Options {
    /// Issues of one job (the first included) before the run fails with its last error.
    int max_attempts = 5;
    /// Per-task deadline when > 0; otherwise adaptive: max(min_task_timeout, 10 x the slowest
    /// job seen x the jobs queued ahead per thread at the worker).
    std::chrono::nanoseconds task_timeout{0};
    std::chrono::nanoseconds min_task_timeout = std::chrono::seconds(10);
    /// The work a Task should carry per worker thread (docs/dds.md, "Batching": 3 ms was the best
    /// of 0.5, 1, 2, 3 and 5 ms for the paper's problem on 2 workers).
    std::chrono::nanoseconds target_batch_time = std::chrono::milliseconds(3);
    /// What one Task or Result costs (a worker's dds_write took 144 us on average here): a batch
    /// carries at least this much work.
    std::chrono::nanoseconds message_overhead = std::chrono::microseconds(150);
    /// A worker thread that gets work gets at least this much of it (docs/dds.md, "Batching"):
    /// cheap work goes to as few workers as it keeps busy.
    std::chrono::nanoseconds min_share_time = std::chrono::milliseconds(2);
    /// Jobs count as uniform when the running mean absolute deviation of their wall time is at
    /// most this fraction of the mean (after min_dispersion_samples answers). Wall times of
    /// different workers are in the same statistics, so workers of unequal speed are not uniform.
    double uniform_dispersion = 0.25;
    int min_dispersion_samples = 16;
    /// A generation of uniform jobs whose share per worker thread is at most this much work goes
    /// out in one round (each worker its share, in as few Tasks as max_batch allows) instead of
    /// batches that follow the answers: nothing is left to balance, and every message saved is a
    /// round of wake-ups on both sides (docs/dds.md, "Batching").
    std::chrono::nanoseconds max_round_time = std::chrono::milliseconds(50);
    size_t max_batch = 64;
    /// Open tasks per worker at most (the Task writer's history depth must be at least this).
    int max_tasks_per_worker = 16;

    Status Validate() const;
  };

  TaskScheduler(Identity identity, Options options);

  // ---- workers (from the registry's events) ----
  /// A ready worker, or new capacity of one: it may get tasks.
  void SetWorker(const std::string& id, uint32_t threads, uint32_t slots);
  /// It gets no new task; its open tasks stay open.
  void PauseWorker(const std::string& id);
  /// Gone: its open tasks are closed and their jobs re-issued. Returns the job attempts it held.
  size_t RemoveWorker(const std::string& id);

  // ---- a generation ----
  /// Starts the next generation (the previous one must be done or abandoned).
  void StartGeneration(std::vector<JobSpec> jobs);
  using Send = std::function<Status(const messages::TaskMessage&)>;
  /// Sends what should go out now through send (a failed send puts the task's jobs back at the
  /// head of the queue and stops sending to that worker until the next call). Returns the number
  /// of tasks sent.
  size_t Dispatch(TimePoint now, const Send& send);
  /// Applies a decoded Result; returns what it dropped.
  std::vector<Drop> OnResult(const messages::ResultMessage& result, TimePoint now);
  /// A Result sample its codec refused (reason: messages::DecodeFailureReason).
  void OnUndecodable(std::string_view reason);
  /// Closes the tasks past their deadline (their jobs are re-issued).
  std::vector<Expiry> Tick(TimePoint now);

  bool GenerationDone() const { return remaining_ == 0; }
  /// Set once a job has failed max_attempts times; the generation cannot complete.
  const std::optional<Status>& failure() const { return failure_; }
  /// The generation's results, in job order (once GenerationDone()).
  std::vector<EpisodeOutcome> TakeResults();

  /// Jobs waiting to be sent.
  size_t queued() const { return queue_.size(); }
  /// Jobs are waiting and no worker may take any.
  bool Stuck() const;
  /// Job attempts in the worker's open tasks.
  size_t InFlight(const std::string& worker) const;
  /// Workers that may get tasks.
  int AcceptingWorkers() const;
  /// The earliest deadline of an open task (nullopt: none open).
  std::optional<TimePoint> NextDeadline() const;
  const SchedulerStats& stats() const { return stats_; }
  /// The running mean of a job's wall time on its worker (0 before the first result).
  double mean_job_seconds() const { return mean_job_s_; }
  /// The running mean absolute deviation of a job's wall time over its mean (0 before the second
  /// answer).
  double job_time_dispersion() const {
    return mean_job_s_ > 0 ? dev_job_s_ / mean_job_s_ : 0.0;
  }
  /// The jobs seen so far take nearly the same time (Options::uniform_dispersion).
  bool JobsUniform() const;
  /// Whether `queued` jobs over workers of `threads` threads in all go out in one round
  /// (Options::max_round_time).
  bool OneRound(size_t queued, uint32_t threads) const;

  // The batching rule (docs/dds.md, "Batching"), from the mean job time seen so far; public for
  // tests and the table in the docs.
  /// Jobs per Task for a worker of these threads (before its share of the queue caps it).
  size_t BatchSize(uint32_t threads) const;
  /// The jobs a worker of these threads and slots should hold at most.
  size_t TargetInFlight(uint32_t threads, uint32_t slots) const;
  /// Of `available` threads, how many `queued` jobs keep busy for min_share_time each (all of
  /// them while the job time is unknown).
  uint32_t ThreadsNeeded(size_t queued, uint32_t available) const;

 private:
  enum class Requeue { kLost, kDeadline, kError };
  struct Attempt {
    uint64_t task_id = 0;
    std::string worker;
    bool open = false;
  };
  struct Job {
    JobSpec spec;
    uint64_t gains_hash = 0;
    std::vector<Attempt> attempts;
    int open_attempts = 0;
    bool done = false;
    bool queued = false;
    std::optional<Requeue> pending;  // why it is queued again (counted when it is re-issued)
    std::string last_error;
    EpisodeOutcome result;
  };
  struct Task {
    std::string worker;
    std::vector<std::pair<uint64_t, uint32_t>> jobs;  // (job id, attempt)
    TimePoint deadline{};
    bool open = true;
    bool current = true;  // of the current generation
  };
  struct Worker {
    uint32_t threads = 1;
    uint32_t slots = 1;
    bool accepting = true;
    size_t jobs_in_flight = 0;
    int tasks_open = 0;
  };

  Job* FindJob(uint64_t job_id);
  void RequeueJob(uint64_t job_id, Requeue why);
  void CloseTask(uint64_t task_id, Task& task, std::optional<Requeue> requeue_open);
  std::chrono::nanoseconds Timeout(const Worker& w, size_t jobs_after) const;
  void Count(const std::string& reason, int64_t entries);
  uint32_t TotalThreads() const;

  Identity identity_;
  Options options_;
  std::map<std::string, Worker> workers_;
  std::unordered_map<uint64_t, Task> tasks_;
  std::set<uint64_t> open_tasks_;
  std::vector<Job> jobs_;  // the current generation: job id = generation_base_ + index
  uint64_t generation_base_ = 1;
  uint64_t next_job_id_ = 1;
  uint64_t next_task_id_ = 1;
  std::deque<size_t> queue_;  // indices into jobs_
  size_t remaining_ = 0;
  std::optional<Status> failure_;
  double mean_job_s_ = 0;
  double slowest_job_s_ = 0;
  double dev_job_s_ = 0;
  int64_t job_samples_ = 0;
  SchedulerStats stats_;
};

}  // namespace dptune::scheduling
