#include "worker/episode_pool.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <memory>

#include "common/check.hpp"

namespace dptune {

EpisodePool::EpisodePool(int threads, Priority priority) : priority_(priority) {
  DPTUNE_CHECK(threads >= 1);
  threads_.reserve(static_cast<size_t>(threads));
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { Loop(); });
}

EpisodePool::~EpisodePool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void EpisodePool::Submit(std::function<void()> fn) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(fn));
  }
  work_ready_.notify_one();
}

size_t EpisodePool::pending() const {
  std::lock_guard lock(mutex_);
  return queue_.size() + running_;
}

void EpisodePool::Loop() {
  if (priority_ == Priority::kBackground) {
    // Throughput work: the thread's own nice +10 (setpriority takes a thread id on Linux) and
    // SCHED_BATCH, so that the process's DDS threads (a task arriving, a result going out) and a
    // coordinator on the same host get a CPU at once instead of after a time slice: on 2 cores
    // with two workers, 10 % of the messages used to wait 0.2-5 ms for one. Lowering one's own
    // priority needs no privilege; where it is refused, the thread stays as it was.
    const auto tid = static_cast<id_t>(::gettid());
    errno = 0;
    const int nice = ::getpriority(PRIO_PROCESS, tid);
    if (errno == 0) (void)::setpriority(PRIO_PROCESS, tid, std::min(nice + 10, 19));
    sched_param param{};
    param.sched_priority = 0;
    (void)pthread_setschedparam(pthread_self(), SCHED_BATCH, &param);
  }
  std::unique_lock lock(mutex_);
  for (;;) {
    work_ready_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and nothing is left
    std::function<void()> fn = std::move(queue_.front());
    queue_.pop_front();
    ++running_;
    lock.unlock();
    fn();
    lock.lock();
    --running_;
  }
}

void EpisodePool::ParallelFor(size_t n, const std::function<void(size_t)>& fn) {
  if (n == 0) return;
  // One queue item per pool thread (at most n), each taking the next index until none is left:
  // the items run in order, and the queue holds a handful of entries, not n.
  struct Shared {
    std::atomic<size_t> next{0};
    std::mutex mutex;
    std::condition_variable done;
    size_t finished = 0;
  };
  auto shared = std::make_shared<Shared>();
  const size_t workers = std::min(n, threads_.size());
  for (size_t w = 0; w < workers; ++w) {
    Submit([shared, n, &fn] {
      for (size_t i = shared->next.fetch_add(1); i < n; i = shared->next.fetch_add(1)) fn(i);
      std::lock_guard lock(shared->mutex);
      ++shared->finished;
      shared->done.notify_all();
    });
  }
  std::unique_lock lock(shared->mutex);
  shared->done.wait(lock, [&] { return shared->finished == workers; });
}

}  // namespace dptune
