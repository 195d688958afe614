// The coordinator dies or is stopped, and `dptune coordinator --resume DIR` finishes the run with
// the result of a run that was never stopped, bit for bit (best.json, history.csv without the
// wall time, evaluations.csv without the worker column), while the workers keep running:
//  - kill -9 mid-run, with a worker frozen on tasks of the dead coordinator that it answers only
//    after the new one runs (those results carry the old session and are refused);
//  - a checkpoint of another config, of another run id, corrupt or truncated: exit 2 with a clear
//    message, before anything goes on DDS, and the results directory is left as it was;
//  - SIGINT with workers: final checkpoint, best.json state "interrupted", report.html, exit 130;
//  - SIGTERM while no worker is left: the same files from the last checkpoint, exit 143;
//  - kill -9 of a multi-objective (MOPSO) run: --resume gives its pareto.csv byte for byte.
#include <map>

#include "coordinator/results/checkpoint_file.hpp"
#include "tests/dds/process_harness.hpp"

namespace dptune::testing {
namespace {

constexpr char kLongOptimizer[] =
    "optimizer { max_iterations: 200 max_stall_iterations: 1000 cache: false prune: false }";

class ResumeTest : public DdsProcessTest {};

TEST_F(ResumeTest, KillNineOfTheCoordinatorThenResumeGivesTheUninterruptedResult) {
  const std::string config = ConfigWith(kLongOptimizer, "long");
  const std::string twin = InProcessTwin(config, "long");
  const std::string out = Path("dds");
  const std::string run_id = "crash-" + std::to_string(::getpid());
  StartWorker("w1");
  Process& frozen = StartWorker("w2");
  Process& first = StartCoordinator(
      {"--run-id", run_id, "-c", config, "-o", out, "--min-workers", "2"}, "first");
  ASSERT_TRUE(WaitForIterations(out, 30, first)) << first.Err();
  // w2 freezes holding tasks of the first coordinator (it keeps getting tasks until its slots
  // are full); it answers them only once the second coordinator is running.
  frozen.Signal(SIGSTOP);
  std::this_thread::sleep_for(150ms);
  EXPECT_EQ(first.Kill9(), 128 + SIGKILL);
  const int checkpointed = CheckpointIterations(out);
  ASSERT_GE(checkpointed, 30);
  ASSERT_LT(checkpointed, 200) << "the run ended before the kill: make it longer";

  // Same run id (from the checkpoint), the config of DIR (no -c).
  Process& second = StartCoordinator({"--resume", out, "--min-workers", "1"}, "second");
  ASSERT_TRUE(WaitForIterations(out, checkpointed + 10, second)) << second.Err();
  frozen.Signal(SIGCONT);
  ASSERT_EQ(second.Wait(kRunPatience), 0) << second.Err();
  ExpectSameResult(out, twin);
  EXPECT_EQ(ReadJson(out + "/best.json")["run_id"], run_id);
  const auto stats = ReadJson(out + "/dds_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  ASSERT_EQ(stats["earlier"].size(), 1u) << stats.dump();
  EXPECT_NE(stats["session"], stats["earlier"][0]["session"]);
  std::printf("resume after kill -9 at iteration %d:\n%s", checkpointed, StatsLine(stats).c_str());
}

// A multi-objective run (cost.objectives) checkpoints its MOPSO state: killed mid-run and
// resumed (DIR's config, no -c) it ends with the uninterrupted run's front and pick.
TEST_F(ResumeTest, KillNineOfAMultiObjectiveCoordinatorThenResumeGivesTheUninterruptedFront) {
  const std::string config = ConfigWith(
      "cost { objectives: [ISE, EFFORT] }\n"
      "optimizer { swarm_size: 20 max_iterations: 80 archive_size: 30 cache: false }",
      "mopso");
  const std::string twin = InProcessTwin(config, "mopso");
  const std::string out = Path("dds");
  StartWorker("m1");
  StartWorker("m2");
  Process& first = StartCoordinator(
      {"--run-id", "mopso-" + std::to_string(::getpid()), "-c", config, "-o", out,
       "--min-workers", "2"},
      "first");
  ASSERT_TRUE(WaitForIterations(out, 10, first)) << first.Err();
  EXPECT_EQ(first.Kill9(), 128 + SIGKILL);
  // (history.csv gets an iteration's row just before its checkpoint: one may be missing.)
  const int checkpointed = CheckpointIterations(out);
  ASSERT_GE(checkpointed, 9);
  ASSERT_LT(checkpointed, 80) << "the run ended before the kill: make it longer";
  EXPECT_NE(Slurp(out + "/checkpoint.textproto").find("mopso {"), std::string::npos);

  Process& second = StartCoordinator({"--resume", out, "--min-workers", "1"}, "second");
  ASSERT_EQ(second.Wait(kRunPatience), 0) << second.Err();
  ExpectSameResult(out, twin);
  EXPECT_EQ(Slurp(out + "/pareto.csv"), Slurp(twin + "/pareto.csv"));
  EXPECT_EQ(ReadJson(out + "/best.json")["pareto_size"], ReadJson(twin + "/best.json")["pareto_size"]);
}

// Workers with slow (fake, 800 ms, deterministic cost) episodes still hold 1.6 s of work of the
// killed coordinator when the new one starts (two jobs each: the coordinator keeps two jobs per
// thread in hand): the queued part is dropped by the workers when the new RunSpec (newer, another
// session) arrives; the running job finishes, and its task's answer is either not sent (the
// worker knows the new session by then) or refused by the new coordinator (`session`). The
// result equals an uninterrupted run on the same kind of workers, and the new coordinator
// accepted exactly the evaluations it still needed.
TEST_F(ResumeTest, WorkOfTheKilledCoordinatorIsDroppedNotAccepted) {
  const std::string config = ConfigWith(
      "optimizer { swarm_size: 8 max_iterations: 4 max_stall_iterations: 1000 cache: false }",
      "slow");
  const std::string pid = std::to_string(::getpid());
  for (const char* name : {"s1", "s2", "u1", "u2"}) {
    Start({"worker", "--threads", "1", "--slots", "4", "--name", name, "--fake-episode-us",
           "800000"},
          std::string("worker-") + name);
  }
  // The reference: an uninterrupted run at the same time, on the same four workers.
  const std::string whole = Path("whole");
  Process& reference = StartCoordinator({"--run-id", "whole-" + pid, "-c", config, "-o", whole,
                                       "--min-workers", "2"},
                                      "whole");
  const std::string out = Path("dds");
  Process& first = StartCoordinator(
      {"--run-id", "stale-" + pid, "-c", config, "-o", out, "--min-workers", "2"}, "first");
  ASSERT_TRUE(WaitForIterations(out, 2, first)) << first.Err();
  // history.csv is written before the checkpoint (by the background writer): on a loaded machine
  // the checkpoint of iteration 2 can land later than the row, so wait for it too.
  for (int i = 0; i < 2500 && CheckpointIterations(out) < 2; ++i) std::this_thread::sleep_for(2ms);
  std::this_thread::sleep_for(100ms);  // into iteration 3: s1, s2 hold 2 jobs each
  EXPECT_EQ(first.Kill9(), 128 + SIGKILL);
  const int checkpointed = CheckpointIterations(out);
  ASSERT_EQ(checkpointed, 2);
  Process& second = Start({"coordinator", "--resume", out, "--min-workers", "2"}, "second");
  ASSERT_EQ(second.Wait(kRunPatience), 0) << second.Err();
  ASSERT_EQ(reference.Wait(kRunPatience), 0) << reference.Err();
  ExpectSameResult(out, whole);
  const auto stats = ReadJson(out + "/dds_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  std::printf("stale work after kill -9:\n%s", StatsLine(stats).c_str());
  EXPECT_EQ(stats["results_accepted"], (4 - checkpointed) * 8) << stats.dump();
  // Whatever stale result reached the new coordinator was refused as another session's (how many
  // arrive depends on timing: results sent before it subscribed never reach it).
  EXPECT_EQ(stats["dropped_total"], stats["dropped"].value("session", 0)) << stats.dump();
  EXPECT_EQ(stats["duplicates"], 0) << stats.dump();
  // The workers log when they drop queued tasks of a replaced coordinator.
  int purged = 0;
  for (auto& child : children_) {
    const std::string err = child->Err();
    if (err.find("has a new coordinator; dropped") != std::string::npos) ++purged;
  }
  // The killed coordinator's work in hand was handled: workers purged queued tasks, or the new
  // coordinator dropped their results as another session's (usually both; which one depends on
  // timing, so the test asks for at least one of them).
  EXPECT_GE(purged + stats["dropped"].value("session", 0), 1)
      << "the killed coordinator's work was neither purged by a worker nor dropped: " << stats.dump();
}

TEST_F(ResumeTest, ForeignCorruptOrTruncatedCheckpointIsRefusedAndLeavesTheDirectoryAlone) {
  const std::string config = ConfigWith(
      "optimizer { max_iterations: 120 max_stall_iterations: 1000 cache: false prune: false }",
      "mid");
  // Another swarm (stop criteria alone may change on resume: issue 13, item 16).
  const std::string other = ConfigWith(
      "optimizer { max_iterations: 120 max_stall_iterations: 1000 cache: false prune: false "
      "swarm_size: 31 }",
      "other");
  const std::string twin = InProcessTwin(config, "mid");
  const std::string out = Path("dds");
  const std::string run_id = "refuse-" + std::to_string(::getpid());
  StartWorker("r1");
  StartWorker("r2");
  Process& first = StartCoordinator(
      {"--run-id", run_id, "-c", config, "-o", out, "--min-workers", "2"}, "first");
  ASSERT_TRUE(WaitForIterations(out, 15, first)) << first.Err();
  EXPECT_EQ(first.Kill9(), 128 + SIGKILL);
  ASSERT_LT(CheckpointIterations(out), 120);

  std::map<std::string, std::string> before;
  for (const auto& entry : fs::directory_iterator(out)) {
    before[entry.path().filename().string()] = Slurp(entry.path().string());
  }
  auto expect_untouched = [&](const std::string& what) {
    std::map<std::string, std::string> now;
    for (const auto& entry : fs::directory_iterator(out)) {
      now[entry.path().filename().string()] = Slurp(entry.path().string());
    }
    EXPECT_TRUE(now == before) << what << ": the results directory changed";
  };
  auto refused = [&](const std::string& args, const std::string& message,
                     const std::string& what) {
    const auto start = Clock::now();
    const CliResult r = RunDptune("coordinator -q --min-workers 2 --resume " + out + " " + args);
    EXPECT_EQ(r.exit_code, 2) << what << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << what << ": " << r.err;
    // Refused before DDS: no waiting for workers, no RunSpec.
    EXPECT_LT(Clock::now() - start, 5s) << what;
    expect_untouched(what);
  };
  refused("-c " + other, "checkpoint belongs to another config", "another config");
  refused("--run-id someone-else", "is of run " + run_id, "another run id");

  const std::string checkpoint = before.at("checkpoint.textproto");
  auto with_checkpoint = [&](const std::string& text, const std::string& message,
                             const std::string& what) {
    std::ofstream(out + "/checkpoint.textproto", std::ios::trunc) << text;
    before["checkpoint.textproto"] = text;
    refused("", message, what);
  };
  with_checkpoint("this is not a checkpoint {", "corrupt or truncated checkpoint", "garbage");
  with_checkpoint("", "corrupt or truncated checkpoint", "empty");
  with_checkpoint(checkpoint.substr(0, checkpoint.size() / 2), "corrupt or truncated checkpoint",
                  "cut in half");
  const size_t evaluations = checkpoint.find("\nevaluations: ");
  ASSERT_NE(evaluations, std::string::npos);
  with_checkpoint(checkpoint.substr(0, evaluations + 1), "corrupt or truncated checkpoint",
                  "cut after the swarm");
  // Cut inside the evaluation count: a shorter number that still parses.
  with_checkpoint(checkpoint.substr(0, evaluations + 15), "corrupt or truncated checkpoint",
                  "cut inside a number");
  const size_t written_by = checkpoint.find("written_by: \"");
  ASSERT_NE(written_by, std::string::npos);
  with_checkpoint(checkpoint.substr(0, written_by + 16), "corrupt or truncated checkpoint",
                  "cut inside the last string");
  // Whole but inconsistent: an evaluation count that does not match the iterations.
  std::string altered = checkpoint;
  altered.replace(evaluations, 14, "\nevaluations: 9");
  with_checkpoint(altered, "checksum mismatch", "altered evaluation count");
  // One digit of the random engine's state changed: it parses, and would resume with exit 0
  // and another result, but for the seal.
  const size_t rng = checkpoint.find("rng_state: \"");
  ASSERT_NE(rng, std::string::npos);
  std::string flipped = checkpoint;
  const size_t digit = flipped.find_first_of("0123456789", rng + 12);
  ASSERT_NE(digit, std::string::npos);
  flipped[digit] = flipped[digit] == '7' ? '8' : '7';
  with_checkpoint(flipped, "checksum mismatch", "a digit of rng_state changed");
  // The altered count sealed again (as a buggy writer would have written it): the seal holds,
  // the count does not agree with the iterations.
  auto body = UnsealCheckpoint(checkpoint, "checkpoint.textproto");
  ASSERT_TRUE(body.ok()) << body.status().message();
  std::string resealed(*body);
  resealed.replace(resealed.find("\nevaluations: "), 14, "\nevaluations: 9");
  with_checkpoint(SealCheckpoint(resealed), "corrupt checkpoint:", "altered count, resealed");

  // The real checkpoint back: the run resumes and ends as if never stopped.
  std::ofstream(out + "/checkpoint.textproto", std::ios::trunc) << checkpoint;
  Process& second = StartCoordinator({"--resume", out, "--min-workers", "2"}, "second");
  ASSERT_EQ(second.Wait(kRunPatience), 0) << second.Err();
  ExpectSameResult(out, twin);
}

TEST_F(ResumeTest, SigintWritesCheckpointPartialBestAndReportThenResumes) {
  const std::string config = ConfigWith(kLongOptimizer, "long");
  const std::string twin = InProcessTwin(config, "long");
  const std::string out = Path("dds");
  StartWorker("i1");
  StartWorker("i2");
  Process& coordinator = StartCoordinator(
      {"--run-id", "sigint-" + std::to_string(::getpid()), "-c", config, "-o", out,
       "--min-workers", "2"},
      "first");
  ASSERT_TRUE(WaitForIterations(out, 30, coordinator)) << coordinator.Err();
  coordinator.Signal(SIGINT);
  ASSERT_EQ(coordinator.Wait(30s), 128 + SIGINT) << coordinator.Err();
  const auto partial = ReadJson(out + "/best.json");
  ASSERT_FALSE(partial.is_discarded());
  EXPECT_EQ(partial["state"], "interrupted");
  EXPECT_EQ(partial["stop_reason"], "running");
  EXPECT_EQ(partial["stop_detail"], "interrupted");
  const int stopped_at = partial["iterations"].get<int>();
  EXPECT_LT(stopped_at, 200);
  EXPECT_EQ(CheckpointIterations(out), stopped_at);
  EXPECT_EQ(IterationsDone(out), stopped_at);
  EXPECT_TRUE(fs::exists(out + "/report.html"));
  EXPECT_TRUE(fs::exists(out + "/dds_stats.json"));
  EXPECT_FALSE(fs::exists(out + "/metrics.json")) << "final metrics belong to a finished run";

  Process& resumed = StartCoordinator({"--resume", out, "--min-workers", "2"}, "second");
  ASSERT_EQ(resumed.Wait(kRunPatience), 0) << resumed.Err();
  ExpectSameResult(out, twin);
  EXPECT_TRUE(fs::exists(out + "/metrics.json"));
}

TEST_F(ResumeTest, SigtermWhileNoWorkerIsLeftKeepsTheLastCheckpointAndWritesPartialResults) {
  const std::string config = ConfigWith(kLongOptimizer, "long");
  const std::string twin = InProcessTwin(config, "long");
  const std::string out = Path("dds");
  Process& only = StartWorker("t1");
  Process& coordinator = StartCoordinator(
      {"--run-id", "sigterm-" + std::to_string(::getpid()), "-c", config, "-o", out,
       "--min-workers", "1"},
      "first");
  ASSERT_TRUE(WaitForIterations(out, 20, coordinator)) << coordinator.Err();
  EXPECT_EQ(only.Kill9(), 128 + SIGKILL);
  std::this_thread::sleep_for(1500ms);  // the lease (1 s) runs out: no live worker
  coordinator.Signal(SIGTERM);
  EXPECT_EQ(coordinator.Wait(30s), 128 + SIGTERM) << coordinator.Err();
  EXPECT_NE(coordinator.Err().find("interrupted while no worker was available"),
            std::string::npos)
      << coordinator.Err();
  const auto partial = ReadJson(out + "/best.json");
  ASSERT_FALSE(partial.is_discarded());
  EXPECT_EQ(partial["state"], "interrupted");
  EXPECT_EQ(partial["stop_detail"], "interrupted");
  const int stopped_at = partial["iterations"].get<int>();
  EXPECT_GE(stopped_at, 20);
  EXPECT_EQ(CheckpointIterations(out), stopped_at);
  EXPECT_EQ(IterationsDone(out), stopped_at);
  EXPECT_TRUE(fs::exists(out + "/report.html"));

  StartWorker("t2");
  Process& resumed = StartCoordinator({"--resume", out, "--min-workers", "1"}, "second");
  ASSERT_EQ(resumed.Wait(kRunPatience), 0) << resumed.Err();
  ExpectSameResult(out, twin);
}

}  // namespace
}  // namespace dptune::testing
