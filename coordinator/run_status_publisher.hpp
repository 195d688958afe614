#pragma once
/// Publishes a run's progress on the RunStatus topic (transient-local, keep-last 1, default
/// partition): what `dptune best` and `dptune status` read from any process on the domain.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/messages/run_status.hpp"
#include "common/dds/participant.hpp"
#include "common/status.hpp"
#include "config/run_setup.hpp"
#include "coordinator/tuning_run.hpp"

namespace dptune {

class RunStatusPublisher final : public RunObserver {
 public:
  /// workers_alive and worker_jobs (each worker's jobs for this run) are asked on every
  /// iteration (either may be empty). results_dir is shown by `dptune status` (made absolute
  /// here). participant must outlive this.
  static Expected<std::unique_ptr<RunStatusPublisher>> Create(
      const dds::Participant& participant, const RunSetup& setup, const std::string& run_id,
      const std::string& results_dir, std::function<int()> workers_alive,
      std::function<std::vector<messages::WorkerJobs>()> worker_jobs = {});
  ~RunStatusPublisher() override;

  /// RUN_RUNNING after an iteration: at most one sample per 100 ms, an iteration that comes
  /// sooner written when the 100 ms have passed, so readers are never more than 100 ms behind.
  /// Nothing on the final report (PublishFinished or PublishInterrupted follows).
  void OnIteration(const IterationReport& report) override;
  /// RUN_STARTING with no best yet.
  Status PublishStarting();
  /// RUN_FINISHED with a stop reason (the final OnIteration has no stop reason).
  Status PublishFinished(const TuningResult& result);
  /// RUN_FAILED with why, keeping the last best.
  Status PublishFailed(const std::string& why);
  /// RUN_INTERRUPTED (SIGINT/SIGTERM), keeping the last best.
  Status PublishInterrupted();

  struct Impl;

 private:
  explicit RunStatusPublisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace dptune
