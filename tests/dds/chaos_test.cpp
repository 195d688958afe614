// Chaos: a run on 4 workers where a random worker is killed with SIGKILL every 1-2 s, 8 times (a
// fresh replacement starts each time, under a new name), and once the coordinator itself is killed
// with SIGKILL and resumed with `coordinator --resume DIR` while the workers go on. The run must
// end with the fault-free result, bit for bit (`run --in-process`, same config and seed). The
// test prints what was re-issued and dropped (dds_stats.json of both coordinator processes).
#include <random>

#include "tests/dds/process_harness.hpp"

namespace dptune::testing {
namespace {

class ChaosTest : public DdsProcessTest {};

TEST_F(ChaosTest, RandomWorkerKillsAndACoordinatorKillGiveTheFaultFreeResult) {
  // ~15 s fault-free on 4 workers of the 2-core machine (episodes in SIMD lanes made 500
  // iterations too short for five kills); the kills add ~1 s each (the lease).
  constexpr int kIterations = 1500;
  constexpr int kMinWorkerKills = 5;
  constexpr int kMaxWorkerKills = 8;  // then the run may finish (keeps the test well under 90 s)
  constexpr int kCoordinatorKillAfter = 3;  // worker kills
  const std::string config = ConfigWith(
      "optimizer { max_iterations: " + std::to_string(kIterations) +
          " max_stall_iterations: 100000 cache: false prune: false }",
      "chaos");
  const std::string twin = InProcessTwin(config, "chaos");
  const std::string out = Path("dds");
  const std::string run_id = "chaos-" + std::to_string(::getpid());

  const unsigned seed = std::random_device{}();
  std::mt19937 random(seed);
  std::printf("chaos seed %u\n", seed);
  int next_name = 0;
  std::vector<std::pair<std::string, Process*>> workers;
  auto start_worker = [&] {
    const std::string name = "c" + std::to_string(++next_name);
    workers.emplace_back(name, &StartWorker(name));
    return name;
  };
  for (int i = 0; i < 4; ++i) start_worker();

  Process* coordinator = &StartCoordinator(
      {"--run-id", run_id, "-c", config, "-o", out, "--min-workers", "4"}, "first");
  ASSERT_TRUE(WaitForIterations(out, 10, *coordinator)) << coordinator->Err();

  const auto begin = Clock::now();
  auto at = [&] { return std::chrono::duration<double>(Clock::now() - begin).count(); };
  int worker_kills = 0;
  bool coordinator_killed = false;
  std::string timeline;
  while (coordinator->Running() && worker_kills < kMaxWorkerKills) {
    // 1-2 s, watching the coordinator.
    const auto pause = std::chrono::milliseconds(1000 + random() % 1001);
    const auto until = Clock::now() + pause;
    while (Clock::now() < until && coordinator->Running()) std::this_thread::sleep_for(5ms);
    if (!coordinator->Running()) break;
    if (worker_kills == kCoordinatorKillAfter && !coordinator_killed) {
      const int done = IterationsDone(out);
      EXPECT_EQ(coordinator->Kill9(), 128 + SIGKILL);
      coordinator_killed = true;
      const int checkpointed = CheckpointIterations(out);
      timeline += "  " + std::to_string(at()) + " s: kill -9 coordinator at iteration " +
                  std::to_string(done) + " (checkpoint " + std::to_string(checkpointed) +
                  "), resume\n";
      ASSERT_LT(checkpointed, kIterations) << "the run ended before the coordinator was killed";
      coordinator = &StartCoordinator({"--resume", out, "--min-workers", "1"}, "second");
      continue;
    }
    const size_t victim = random() % workers.size();
    EXPECT_EQ(workers[victim].second->Kill9(), 128 + SIGKILL);
    ++worker_kills;
    const std::string killed = workers[victim].first;
    workers.erase(workers.begin() + static_cast<std::ptrdiff_t>(victim));
    const std::string started = start_worker();
    timeline += "  " + std::to_string(at()) + " s: kill -9 worker " + killed + " at iteration " +
                std::to_string(IterationsDone(out)) + ", start " + started + "\n";
  }
  ASSERT_EQ(coordinator->Wait(kRunPatience), 0) << coordinator->Err();
  std::printf("chaos timeline (%d worker kills):\n%s", worker_kills, timeline.c_str());
  ASSERT_TRUE(coordinator_killed) << "the run ended before the coordinator kill: make it longer";
  ASSERT_GE(worker_kills, kMinWorkerKills) << "the run ended too early: make it longer";

  ExpectSameResult(out, twin);
  const auto stats = ReadJson(out + "/dds_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  std::printf("chaos dds_stats.json:\n%s", StatsLine(stats).c_str());
  ASSERT_EQ(stats["earlier"].size(), 1u) << stats.dump();
  int64_t lost = 0, reissued_lost = 0;
  for (const auto* s : {&stats, &stats["earlier"][0]}) {
    lost += (*s)["workers_lost"].get<int64_t>();
    reissued_lost += (*s)["reissued_lost"].get<int64_t>();
    // Only results of the killed coordinator's tasks may be refused, nothing else.
    for (const auto& [reason, n] : (*s)["dropped"].items()) {
      EXPECT_EQ(reason, "session") << n << " dropped: " << s->dump();
    }
  }
  EXPECT_GE(lost, 1) << stats.dump();
  EXPECT_GE(reissued_lost, 1) << stats.dump();
}

}  // namespace
}  // namespace dptune::testing
