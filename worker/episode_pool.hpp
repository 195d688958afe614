#pragma once
/// The episode threads of a process: one fixed pool, shared by the in-process evaluator
/// (coordinator/local_evaluator.hpp) and the DDS worker node (worker/node/worker_node.hpp).

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace dptune {

class EpisodePool {
 public:
  /// How its threads are scheduled against the other threads of the host.
  enum class Priority {
    kNormal,      ///< as any thread (the in-process evaluator: nothing else to wait for)
    kBackground,  ///< nice +10 and SCHED_BATCH (Linux): a worker's episodes never delay its own
                  ///< DDS threads, nor a coordinator's on the same host, by a time slice
  };
  /// threads >= 1.
  explicit EpisodePool(int threads, Priority priority = Priority::kNormal);
  /// Runs what is queued, then joins the threads.
  ~EpisodePool();
  EpisodePool(const EpisodePool&) = delete;
  EpisodePool& operator=(const EpisodePool&) = delete;

  /// Queues fn (FIFO); a pool thread runs it. fn must not throw.
  void Submit(std::function<void()> fn);
  /// Runs fn(0) .. fn(n - 1) on the pool threads and returns when all have returned (the caller
  /// only waits). Items are taken in order, one at a time, so a slow item does not hold up the
  /// rest; fn must not throw.
  void ParallelFor(size_t n, const std::function<void(size_t)>& fn);

  int threads() const { return static_cast<int>(threads_.size()); }
  /// Items queued or running.
  size_t pending() const;

 private:
  void Loop();

  const Priority priority_;
  mutable std::mutex mutex_;
  std::condition_variable work_ready_;
  std::deque<std::function<void()>> queue_;
  size_t running_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace dptune
