#include "coordinator/run_status_publisher.hpp"

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "common/dds/messages/limits.hpp"
#include "common/dds/messages/run_status.hpp"
#include "common/dds/qos.hpp"
#include "common/logging.hpp"
#include "common/process.hpp"

namespace dptune {
namespace {

int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

// RUNNING samples: one per iteration, but at most one per kMinInterval. An iteration that comes
// sooner is held and written by the flusher thread when the interval has passed (unless a newer
// one replaced it), so a reader's newest sample is never more than kMinInterval behind the run
// however fast or slow iterations come. Every Write goes through `mutex` (the flusher and the
// run's thread share `status` and the writer).
struct RunStatusPublisher::Impl {
  static constexpr std::chrono::milliseconds kMinInterval{100};

  Impl(messages::TopicOf<messages::RunStatusMessage> t, dds::Publisher p,
       messages::RunStatusWriter w, std::function<int()> alive,
       std::function<std::vector<messages::WorkerJobs>()> jobs)
      : topic(std::move(t)),
        publisher(std::move(p)),
        writer(std::move(w)),
        workers_alive(std::move(alive)),
        worker_jobs(std::move(jobs)) {}
  ~Impl() {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    wake.notify_all();
    if (flusher.joinable()) flusher.join();
  }

  messages::TopicOf<messages::RunStatusMessage> topic;
  dds::Publisher publisher;
  messages::RunStatusWriter writer;
  std::function<int()> workers_alive;
  std::function<std::vector<messages::WorkerJobs>()> worker_jobs;
  size_t scenarios = 1;

  std::mutex mutex;
  std::condition_variable wake;
  bool stopping = false;
  bool pending = false;  // a RUNNING sample waits for kMinInterval to pass
  std::chrono::steady_clock::time_point last_running_write{};
  // The sample, kept between writes so that Failed/Finished keep the best.
  messages::RunStatusMessage status;
  std::thread flusher;  // started on the first held sample

  void SetProgress(int iteration, int64_t evaluations, int64_t cache_hits, double best_cost,
                   const std::vector<double>& best_gains, double elapsed_s) {
    status.iteration = static_cast<uint32_t>(iteration);
    status.evaluations = static_cast<uint64_t>(evaluations);
    status.episodes = status.evaluations * scenarios;
    status.cache_hits = static_cast<uint64_t>(cache_hits);
    status.best_cost = best_cost;
    status.best_gains = best_gains;
    status.elapsed_s = elapsed_s;
  }

  // On the run's thread only: both read the evaluator's registry and scheduler.
  void CountWorkers() {
    status.workers_alive = workers_alive ? static_cast<uint32_t>(workers_alive()) : 0;
    // (Encode keeps the first kMaxRunWorkers: the most jobs, as jobs_by_worker sorts them.)
    if (worker_jobs) status.workers = worker_jobs();
  }

  // Caller holds mutex.
  Status Write(messages::RunState state, const std::string& stop_reason) {
    status.state = state;
    status.stop_reason = stop_reason;
    status.updated_unix_ms = UnixMs();
    pending = false;
    if (state == messages::RunState::kRunning) {
      last_running_write = std::chrono::steady_clock::now();
    }
    return writer.Write(status);
  }

  void WriteRunning() {
    if (Status st = Write(messages::RunState::kRunning, "running"); !st.ok()) {
      spdlog::warn("run {}: RunStatus: {}", status.run_id, st.message());
    }
  }

  void FlushLoop() {
    std::unique_lock lock(mutex);
    while (!stopping) {
      if (!pending) {
        wake.wait(lock);
        continue;
      }
      const auto due = last_running_write + kMinInterval;
      if (wake.wait_until(lock, due) == std::cv_status::timeout && pending && !stopping) {
        WriteRunning();
      }
    }
  }
};

Expected<std::unique_ptr<RunStatusPublisher>> RunStatusPublisher::Create(
    const dds::Participant& participant, const RunSetup& setup, const std::string& run_id,
    const std::string& results_dir, std::function<int()> workers_alive,
    std::function<std::vector<messages::WorkerJobs>()> worker_jobs) {
  auto topic = messages::CreateTopic<messages::RunStatusMessage>(participant);
  if (!topic.ok()) return topic.status();
  auto publisher = participant.CreatePublisher();
  if (!publisher.ok()) return publisher.status();
  auto writer = messages::RunStatusWriter::Create(*publisher, *topic, dds::RunStatusQos());
  if (!writer.ok()) return writer.status();
  auto impl = std::make_unique<Impl>(std::move(*topic), std::move(*publisher), std::move(*writer),
                                     std::move(workers_alive), std::move(worker_jobs));
  messages::RunStatusMessage& s = impl->status;
  s.run_id = run_id;
  s.protocol = messages::kProtocol;
  s.spec_hash = setup.config_hash;
  s.seed = setup.swarm.seed;
  s.max_iterations = static_cast<uint32_t>(setup.swarm.max_iterations);
  s.gain_names = setup.names;
  s.best_cost = std::numeric_limits<double>::infinity();
  s.host = ThisHost();
  s.pid = static_cast<int32_t>(::getpid());
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(results_dir, ec);
  s.results_dir = ec ? results_dir : absolute.lexically_normal().string();
  impl->scenarios = std::max<size_t>(setup.scenarios.size(), 1);
  return std::unique_ptr<RunStatusPublisher>(new RunStatusPublisher(std::move(impl)));
}

RunStatusPublisher::RunStatusPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RunStatusPublisher::~RunStatusPublisher() = default;

void RunStatusPublisher::OnIteration(const IterationReport& r) {
  std::unique_lock lock(impl_->mutex);
  impl_->SetProgress(r.iteration, r.evaluations, r.cache_hits, r.best_cost, r.best_position,
                     r.elapsed_s);
  impl_->CountWorkers();
  if (r.finished) {  // PublishFinished follows with the stop reason
    impl_->pending = false;
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - impl_->last_running_write >= Impl::kMinInterval) {
    impl_->WriteRunning();
    return;
  }
  impl_->pending = true;
  if (!impl_->flusher.joinable()) {
    impl_->flusher = std::thread([impl = impl_.get()] { impl->FlushLoop(); });
  }
  lock.unlock();
  impl_->wake.notify_all();
}

Status RunStatusPublisher::PublishStarting() {
  std::lock_guard lock(impl_->mutex);
  impl_->CountWorkers();
  return impl_->Write(messages::RunState::kStarting, "starting");
}

Status RunStatusPublisher::PublishFinished(const TuningResult& result) {
  std::lock_guard lock(impl_->mutex);
  impl_->CountWorkers();
  impl_->SetProgress(result.iterations, result.evaluations, result.cache_hits, result.best_cost,
                     result.best_position, result.elapsed_s);
  const std::string reason =
      result.stop_detail.empty() ? std::string(pso::ToString(result.stop_reason))
                                 : result.stop_detail;
  return impl_->Write(messages::RunState::kFinished, reason);
}

Status RunStatusPublisher::PublishFailed(const std::string& why) {
  std::lock_guard lock(impl_->mutex);
  impl_->CountWorkers();
  return impl_->Write(messages::RunState::kFailed, why);
}

Status RunStatusPublisher::PublishInterrupted() {
  std::lock_guard lock(impl_->mutex);
  impl_->CountWorkers();
  return impl_->Write(messages::RunState::kInterrupted, "interrupted");
}

}  // namespace dptune
