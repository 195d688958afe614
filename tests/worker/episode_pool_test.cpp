// The episode pool shared by the in-process evaluator and the worker node (label threads: it
// runs under ThreadSanitizer too).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "worker/episode_pool.hpp"

namespace dptune {
namespace {

TEST(EpisodePoolTest, ParallelForRunsEveryIndexOnceAndWaitsForAll) {
  for (int threads : {1, 2, 7}) {
    EpisodePool pool(threads);
    std::vector<std::atomic<int>> seen(1000);
    pool.ParallelFor(seen.size(), [&](size_t i) { seen[i].fetch_add(1); });
    for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i].load(), 1) << threads << " " << i;
    pool.ParallelFor(0, [](size_t) { ADD_FAILURE() << "no index"; });
  }
}

TEST(EpisodePoolTest, ParallelForUsesEveryThread) {
  EpisodePool pool(4);
  std::mutex m;
  std::condition_variable cv;
  int inside = 0;
  bool all_in = false;
  // Each item waits until four run at once: only possible if four threads take items.
  pool.ParallelFor(4, [&](size_t) {
    std::unique_lock lock(m);
    if (++inside == 4) all_in = true;
    cv.notify_all();
    EXPECT_TRUE(cv.wait_for(lock, std::chrono::seconds(30), [&] { return all_in; }));
  });
  EXPECT_TRUE(all_in);
}

TEST(EpisodePoolTest, SubmittedWorkRunsInOrderOnOneThreadAndBeforeDestruction) {
  std::vector<int> order;
  std::atomic<size_t> pending_seen{0};
  {
    EpisodePool pool(1);
    for (int i = 0; i < 100; ++i) pool.Submit([&order, i] { order.push_back(i); });
    pending_seen = pool.pending();
  }  // the destructor runs what is queued
  ASSERT_EQ(order.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(order[static_cast<size_t>(i)], i);
  EXPECT_LE(pending_seen.load(), 100u);
}

TEST(EpisodePoolTest, SubmitAndParallelForShareThePool) {
  std::atomic<int> submitted{0};
  std::atomic<int> looped{0};
  {
    EpisodePool pool(2);
    for (int i = 0; i < 50; ++i) pool.Submit([&] { submitted.fetch_add(1); });
    pool.ParallelFor(50, [&](size_t) { looped.fetch_add(1); });
    EXPECT_EQ(looped.load(), 50);  // ParallelFor waits for its own items
  }
  EXPECT_EQ(submitted.load(), 50);  // and the pool for the rest before it goes
}

}  // namespace
}  // namespace dptune
