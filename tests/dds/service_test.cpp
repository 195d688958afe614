// The distributed service as users run it: real `dptune coordinator` / `dptune worker` processes
// on loopback. Every test gets its own Discovery/Tag (CYCLONEDDS_URI in its environment, inherited
// by the processes it starts), so tests of this binary can run in parallel (ctest -j).
//
// The results of a DDS run must equal `run --in-process` bit for bit: best.json's cost and
// gains, every history.csv value but the wall time, and every cost of evaluations.csv.

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/dds/config.hpp"
#include "common/dds/messages/limits.hpp"
#include "common/dds/messages/run_spec.hpp"
#include "common/dds/messages/task.hpp"
#include "common/dds/messages/traits.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/reader.hpp"
#include "common/dds/sample.hpp"
#include "common/dds/topic.hpp"
#include "common/dds/waitset.hpp"
#include "common/dds/writer.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/dds/process_harness.hpp"
#include "tests/support/must.hpp"
#include "tests/support/sanitized.hpp"

namespace dptune::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class DdsServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshDir("dds-" + CurrentTestName());
    tag_ = "dptune-dds-test-" + std::to_string(::getpid()) + "-" + CurrentTestName();
    ::setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml(tag_).c_str(), 1);
  }
  void TearDown() override {
    children_.clear();
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string Path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  /// The paper's config with more iterations, no stall stop, no cache and no pruning: every
  /// iteration simulates the whole swarm to the end.
  std::string SlowConfig(int iterations) {
    std::string text = Slurp(std::string(DPTUNE_SOURCE_DIR) + "/configs/paper.textproto");
    auto replace = [&](const std::string& from, const std::string& to) {
      const size_t at = text.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) text.replace(at, from.size(), to);
    };
    replace("max_iterations: 500", "max_iterations: " + std::to_string(iterations));
    replace("max_stall_iterations: 20", "max_stall_iterations: 100000");
    replace("  seed: 1\n", "  seed: 1\n  cache: false\n  prune: false\n");
    const std::string path = Path("slow-" + std::to_string(iterations) + ".textproto");
    std::ofstream(path) << text;
    return path;
  }

  Process& Start(const std::vector<std::string>& args, const std::string& log) {
    children_.push_back(std::make_unique<Process>(DptuneArgv(args), Path(log)));
    EXPECT_GT(children_.back()->pid(), 0);
    return *children_.back();
  }
  Process& StartWorker(const std::string& name, int threads = 1, int slots = 2) {
    return Start({"worker", "--threads", std::to_string(threads), "--slots", std::to_string(slots),
                  "--name", name},
                 "worker-" + name);
  }
  Process& StartCoordinator(const std::string& run_id, const std::string& config,
                          const std::string& out, int min_workers,
                          const std::vector<std::string>& extra = {}, bool quiet = true) {
    std::vector<std::string> args = {"coordinator", "--run-id", run_id, "-o", out,
                                     "--min-workers", std::to_string(min_workers)};
    if (quiet) args.push_back("-q");  // -q also hides warnings
    if (!config.empty()) {
      args.push_back("-c");
      args.push_back(config);
    }
    args.insert(args.end(), extra.begin(), extra.end());
    return Start(args, "coordinator-" + run_id);
  }

  /// `dptune run --in-process` with the same config and seed: the reference.
  std::string InProcessTwin(const std::string& config, const std::string& seed,
                            const std::string& name) {
    const std::string out = Path("twin-" + name);
    std::string args = "run --in-process --threads 2 -q -o " + out;
    if (!config.empty()) args += " -c " + config;
    if (!seed.empty()) args += " --seed " + seed;
    const CliResult r = RunDptune(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }

  std::vector<std::unique_ptr<Process>> children_;
  std::string dir_;
  std::string tag_;
};

TEST_F(DdsServiceTest, PaperRunOnThreeWorkersMatchesInProcessBitForBit) {
  const std::string twin = InProcessTwin("", "", "paper");
  for (const char* name : {"a", "b", "c"}) StartWorker(name);
  const std::string out = Path("dds");
  Process& coordinator = StartCoordinator("paper-" + std::to_string(::getpid()), "", out, 3);
  ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
  ExpectSameResult(out, twin);
  // Cached rows name the worker that simulated the candidate first.
  EXPECT_EQ(WorkersInEvaluations(out), (std::set<std::string>{"a", "b", "c"}));
  const auto stats = ReadJson(out + "/dds_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  EXPECT_EQ(stats["dropped_total"], 0);
  EXPECT_EQ(stats["workers_seen"], 3);
  // The batching rule's view of the episodes (whether it used one round depends on how evenly
  // this machine ran them, so only the keys' sense is asserted).
  EXPECT_GE(stats["job_time_dispersion"].get<double>(), 0.0) << stats.dump();
  EXPECT_GE(stats["one_round_dispatches"].get<int64_t>(), 0) << stats.dump();
  EXPECT_LE(stats["one_round_dispatches"].get<int64_t>(), stats["batches_issued"].get<int64_t>())
      << stats.dump();
  // `dptune best --dir` reads the finished run's best.json.
  const CliResult best = RunDptune("best --json --dir " + out);
  ASSERT_EQ(best.exit_code, 0) << best.err;
  const auto j = nlohmann::json::parse(best.out);
  EXPECT_EQ(j["cost"].get<double>(), ReadJson(out + "/best.json")["cost"].get<double>());
  for (const char* key : {"run_id", "cost", "gains", "iterations", "evaluations", "cache_hits",
                          "stop_reason", "seed", "elapsed_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
}

TEST_F(DdsServiceTest, RunCommandWithLocalWorkersMatchesInProcess) {
  const std::string twin = InProcessTwin("", "5", "paper-seed5");
  const std::string out = Path("run");
  const CliResult r = RunDptune("run -w 2 --seed 5 -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectSameResult(out, twin);
  EXPECT_NE(r.out.find("best ISE"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("iter"), std::string::npos) << "progress lines: " << r.err;
  EXPECT_TRUE(fs::exists(out + "/report.html"));
}

// Issue 13, item 1: `dptune run` can be watched from another shell of the host. Its coordinator
// and workers are on loopback without a discovery tag of their own, and `status`/`best` without
// CYCLONEDDS_URI include loopback (here: the untagged loopback config, as traffic stays on lo).
// Two runs at once stay apart: each run's workers serve only their run. `--private` hides a run.
TEST_F(DdsServiceTest, ARunIsWatchableFromAnotherShellAndAPrivateOneIsNot) {
  const std::string config = SlowConfig(100000);
  const std::string pid = std::to_string(::getpid());
  const std::string open_id = "watch-" + pid, private_id = "hidden-" + pid;
  const std::string out = Path("open"), hidden = Path("hidden");
  Process& open = Start({"run", "-w", "1", "-c", config, "--run-id", open_id, "-o", out}, "open");
  Process& closed = Start({"run", "-w", "1", "--private", "-c", config, "--run-id", private_id,
                         "-o", hidden},
                        "hidden");
  ASSERT_TRUE(WaitForIterations(out, 2, open)) << open.Err();
  ASSERT_TRUE(WaitForIterations(hidden, 2, closed)) << closed.Err();
  ::setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml().c_str(), 1);
  const CliResult status = RunDptune("status --json --timeout 5");
  const CliResult best = RunDptune("best --json --run-id " + open_id);
  const CliResult best_hidden = RunDptune("best --timeout 1 --run-id " + private_id);
  ::setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml(tag_).c_str(), 1);
  // A coordinator that waits for workers has no best yet: "n/a", not "inf" (issue 13, item 2).
  Process& waiting = StartCoordinator("waiting-" + pid, "", Path("waiting"), 3);
  std::string waiting_text;
  for (int i = 0; i < 50 && waiting_text.find("waiting-" + pid) == std::string::npos; ++i) {
    waiting_text = RunDptune("status --timeout 1").out;
  }
  waiting.Signal(SIGTERM);
  open.Signal(SIGINT);
  closed.Signal(SIGINT);
  EXPECT_EQ(open.Wait(kRunPatience), 130) << open.Err();
  EXPECT_EQ(closed.Wait(kRunPatience), 130) << closed.Err();

  ASSERT_EQ(status.exit_code, 0) << status.err;
  const auto j = nlohmann::json::parse(status.out);
  std::set<std::string> runs, workers;
  for (const auto& r : j["runs"]) runs.insert(r["run_id"].get<std::string>());
  for (const auto& w : j["workers"]) workers.insert(w["name"].get<std::string>());
  EXPECT_EQ(runs.count(open_id), 1u) << status.out;
  EXPECT_EQ(runs.count(private_id), 0u) << status.out;
  EXPECT_EQ(workers.count("local-" + std::to_string(open.pid()) + "-0"), 1u) << status.out;
  EXPECT_EQ(workers.count("local-" + std::to_string(closed.pid()) + "-0"), 0u) << status.out;
  // What an operator needs of the run (issue 13, item 2), each counter once.
  for (const auto& r : j["runs"]) {
    if (r["run_id"] != open_id) continue;
    EXPECT_EQ(r["state"], "running");
    EXPECT_GT(r["elapsed_s"].get<double>(), 0.0);
    EXPECT_EQ(r["episodes"], r["evaluations"]) << "one case";
    EXPECT_EQ(r["simulated"].get<int64_t>(),
              r["episodes"].get<int64_t>() - r["cache_hits"].get<int64_t>());
    EXPECT_GT(r["simulated_per_s"].get<double>(), 0.0);
    EXPECT_TRUE(r["eta_s"].is_number()) << r.dump();
    EXPECT_EQ(r["best_gains"].size(), 3u) << r.dump();
    EXPECT_EQ(r["results_dir"], fs::absolute(out).string());
    EXPECT_EQ(r["workers_alive"], 1);
    // Its worker's share of it: two iterations were done, all by that one worker.
    ASSERT_EQ(r["workers"].size(), 1u) << r.dump();
    EXPECT_EQ(r["workers"][0]["name"], "local-" + std::to_string(open.pid()) + "-0");
    EXPECT_GE(r["workers"][0]["jobs_done"].get<int64_t>(), 2 * 4) << r.dump();
    EXPECT_LE(r["workers"][0]["jobs_done"].get<uint64_t>(), r["simulated"].get<uint64_t>());
  }
  for (const auto& w : j["workers"]) {
    EXPECT_LE(w["running"].get<int>(), w["threads"].get<int>()) << w.dump();
    EXPECT_EQ(w["in_hand"], w["busy"]) << w.dump();
    if (w["name"] == "local-" + std::to_string(open.pid()) + "-0") {
      ASSERT_EQ(w["runs"].size(), 1u) << w.dump();
      EXPECT_EQ(w["runs"][0]["run_id"], open_id);
      EXPECT_GT(w["runs"][0]["jobs_done"].get<int64_t>(), 0) << w.dump();
    }
  }
  EXPECT_NE(waiting_text.find("waiting-" + pid), std::string::npos) << waiting_text;
  const size_t row = waiting_text.find("waiting-" + pid);
  EXPECT_NE(waiting_text.substr(row, waiting_text.find('\n', row) - row).find(" n/a "),
            std::string::npos)
      << waiting_text;
  ASSERT_EQ(best.exit_code, 0) << best.err;
  EXPECT_EQ(nlohmann::json::parse(best.out)["run_id"], open_id) << best.out;
  EXPECT_NE(best_hidden.exit_code, 0) << best_hidden.out;
  // The run says how to watch it; the private one says it cannot be watched.
  EXPECT_NE(open.Err().find("dptune best --run-id " + open_id), std::string::npos) << open.Err();
  EXPECT_NE(closed.Err().find("--private"), std::string::npos) << closed.Err();
  EXPECT_EQ(WorkersInEvaluations(out),
            std::set<std::string>{"local-" + std::to_string(open.pid()) + "-0"});
}

TEST_F(DdsServiceTest, KillNineOfAWorkerHoldingTasksLosesNothing) {
  // Under a sanitizer (the end-to-end subset) half as long: the kill still comes mid-run, at
  // iteration 15 of 40 (270 s under ASan on a 2-core machine at 30 of 80).
  const int iterations = kSanitized ? 40 : 80;
  const std::string config = SlowConfig(iterations);
  const std::string twin = InProcessTwin(config, "", "slow");
  const std::string out = Path("dds");
  StartWorker("k1");
  Process& victim = StartWorker("k2");
  StartWorker("k3");
  Process& coordinator = StartCoordinator("kill-" + std::to_string(::getpid()), config, out, 3);
  ASSERT_TRUE(WaitForIterations(out, iterations * 3 / 8, coordinator)) << coordinator.Err();
  // SIGSTOP first: the coordinator keeps assigning to the frozen worker until its slots are
  // full, so the SIGKILL certainly hits a worker with tasks in hand, mid-iteration.
  victim.Signal(SIGSTOP);
  std::this_thread::sleep_for(200ms);
  victim.Signal(SIGKILL);
  EXPECT_EQ(victim.Wait(5000ms), 128 + SIGKILL);
  ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
  ExpectSameResult(out, twin);
  const auto stats = ReadJson(out + "/dds_stats.json");
  EXPECT_GE(stats["reissued_lost"].get<int>(), 1) << stats.dump();
  EXPECT_EQ(stats["workers_lost"], 1) << stats.dump();
  EXPECT_EQ(stats["dropped_total"], 0) << stats.dump();
}

// A worker killed and restarted at once under the same --name: the new process renews the
// WorkerStatus instance before the old one's lease (1 s) expires, so the instance never looks
// lost (and Cyclone keeps the dead writer matched for the 10 s participant lease). The
// coordinator sees the first writer fall silent (1.5 s) and re-issues the dead process's tasks
// then, not at their deadline (>= 10 s; reissued_deadline stays 0). Should the restart lose the
// race with the lease, the ordinary loss path re-issues them: the assertions hold either way, and
// without the check they fail whenever the restart wins (the usual case on loopback).
TEST_F(DdsServiceTest, AWorkerRestartedUnderItsNameGetsItsLostTasksReissuedAtOnce) {
  const std::string config = SlowConfig(80);
  const std::string twin = InProcessTwin(config, "", "slow");
  const std::string out = Path("dds");
  StartWorker("r1");
  Process& victim = StartWorker("r2");
  Process& coordinator = StartCoordinator("restart-" + std::to_string(::getpid()), config, out, 2);
  ASSERT_TRUE(WaitForIterations(out, 20, coordinator)) << coordinator.Err();
  victim.Signal(SIGSTOP);  // its slots fill with tasks it will never answer
  std::this_thread::sleep_for(200ms);
  victim.Signal(SIGKILL);
  EXPECT_EQ(victim.Wait(5000ms), 128 + SIGKILL);
  Start({"worker", "--threads", "1", "--slots", "2", "--name", "r2"}, "worker-r2-restarted");
  ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
  ExpectSameResult(out, twin);
  const auto stats = ReadJson(out + "/dds_stats.json");
  EXPECT_GE(stats["reissued_lost"].get<int>(), 1) << stats.dump();
  EXPECT_EQ(stats["reissued_deadline"], 0) << stats.dump();
  EXPECT_EQ(stats["dropped_total"], 0) << stats.dump();
}

TEST_F(DdsServiceTest, LateJoinerGetsWorkSigtermLeavesCleanlyBestAndStatusAnswer) {
  // 200 iterations: after the 60th, three query processes and a SIGTERM still find the run going
  // (80 left a margin of well under a second on a loaded machine).
  const std::string config = SlowConfig(200);
  const std::string twin = InProcessTwin(config, "", "slow");
  const std::string out = Path("dds");
  const std::string run_id = "late-" + std::to_string(::getpid());
  Process& early = StartWorker("early");
  Process& coordinator = StartCoordinator(run_id, config, out, 1);
  ASSERT_TRUE(WaitForIterations(out, 20, coordinator)) << coordinator.Err();
  StartWorker("late");  // joins a running run: gets the RunSpec (transient-local) and tasks
  ASSERT_TRUE(WaitForIterations(out, 60, coordinator)) << coordinator.Err();
  // RunStatus trails the run by at most 100 ms (one sample per 100 ms, the newest flushed when
  // they have passed): past that, every reader sees iteration 60 or later.
  std::this_thread::sleep_for(150ms);

  // `dptune best` and `dptune status` from other processes while the run goes on.
  const CliResult best = RunDptune("best --json --timeout 20 --run-id " + run_id);
  ASSERT_EQ(best.exit_code, 0) << best.err;
  const auto b = nlohmann::json::parse(best.out);
  EXPECT_EQ(b["run_id"], run_id);
  EXPECT_EQ(b["stop_reason"], "running");
  EXPECT_GE(b["iterations"].get<int>(), 60);
  EXPECT_TRUE(std::isfinite(b["cost"].get<double>()));
  EXPECT_EQ(b["gains"].size(), 3u);
  EXPECT_EQ(b["seed"], 1);
  const CliResult text = RunDptune("best --run-id " + run_id);
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("best ISE"), std::string::npos) << text.out;
  const CliResult status = RunDptune("status --json --timeout 5");
  ASSERT_EQ(status.exit_code, 0) << status.err;
  const auto s = nlohmann::json::parse(status.out);
  std::set<std::string> runs, workers;
  for (const auto& r : s["runs"]) runs.insert(r["run_id"].get<std::string>());
  for (const auto& w : s["workers"]) workers.insert(w["name"].get<std::string>());
  EXPECT_TRUE(runs.count(run_id)) << status.out;
  EXPECT_EQ(workers, (std::set<std::string>{"early", "late"})) << status.out;

  // SIGTERM: the early worker finishes what it holds, says goodbye and exits 0.
  early.Signal(SIGTERM);
  EXPECT_EQ(early.Wait(30000ms), 0) << early.Err();
  ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
  ExpectSameResult(out, twin);
  EXPECT_EQ(WorkersInEvaluations(out), (std::set<std::string>{"early", "late"}));
  const auto stats = ReadJson(out + "/dds_stats.json");
  EXPECT_EQ(stats["workers_seen"], 2) << stats.dump();
  EXPECT_EQ(stats["workers_lost"], 0) << "a clean leave is not a loss: " << stats.dump();
  EXPECT_EQ(stats["dropped_total"], 0) << stats.dump();
}

TEST_F(DdsServiceTest, TwoConcurrentRunsOnOneDomainDoNotCrosstalk) {
  const std::string config = SlowConfig(80);
  const std::string twin3 = InProcessTwin(config, "3", "seed3");
  const std::string twin4 = InProcessTwin(config, "4", "seed4");
  StartWorker("s1");
  StartWorker("s2");
  const std::string out3 = Path("dds3"), out4 = Path("dds4");
  const std::string pid = std::to_string(::getpid());
  Process& c3 = StartCoordinator("twin3-" + pid, config, out3, 2, {"--seed", "3"});
  Process& c4 = StartCoordinator("twin4-" + pid, config, out4, 2, {"--seed", "4"});
  ASSERT_TRUE(WaitForIterations(out3, 2, c3)) << c3.Err();
  ASSERT_TRUE(WaitForIterations(out4, 2, c4)) << c4.Err();
  EXPECT_LT(IterationsDone(out3), 80) << "the runs overlap";
  EXPECT_LT(IterationsDone(out4), 80) << "the runs overlap";
  ASSERT_EQ(c3.Wait(kRunPatience), 0) << c3.Err();
  ASSERT_EQ(c4.Wait(kRunPatience), 0) << c4.Err();
  ExpectSameResult(out3, twin3);
  ExpectSameResult(out4, twin4);
  for (const std::string& out : {out3, out4}) {
    const auto stats = ReadJson(out + "/dds_stats.json");
    EXPECT_EQ(stats["dropped_total"], 0) << stats.dump();
    EXPECT_EQ(stats["late"], 0) << stats.dump();
    EXPECT_EQ(stats["duplicates"], 0) << stats.dump();
  }
}

/// A writer on the domain that answers every task it overhears with forged results (raw wire
/// samples, as another implementation or a forger could write them, past what the codec's Encode
/// allows), and sends results for tasks that do not exist or belong to another run.
class Rogue {
 public:
  Rogue(const std::string& tag, const std::string& run_id, const std::vector<std::string>& workers)
      : run_id_(run_id) {
    dds::ParticipantOptions o;
    o.config = dds::LoopbackConfigXml(tag);
    participant_.emplace(Must(dds::Participant::Create(o)));
    std::vector<std::string> partitions;
    for (const auto& w : workers) partitions.push_back(dds::WorkerPartition(w));
    task_topic_.emplace(Must(messages::CreateTopic<messages::TaskMessage>(*participant_)));
    result_topic_.emplace(Must(dds::Topic<dptune_v2_Result>::Create(*participant_)));
    task_sub_.emplace(Must(participant_->CreateSubscriber(partitions)));
    result_pub_.emplace(Must(participant_->CreatePublisher({dds::RunPartition(run_id)})));
    tasks_.emplace(Must(messages::TaskReader::Create(*task_sub_, *task_topic_, dds::TaskReaderQos())));
    results_.emplace(Must(dds::Writer<dptune_v2_Result>::Create(*result_pub_, *result_topic_,
                                                                dds::ResultWriterQos())));
    waitset_.emplace(Must(dds::WaitSet::Create(*participant_)));
    EXPECT_TRUE(waitset_->AttachReader(*tasks_, 1).ok());
    thread_ = std::thread([this] { Loop(); });
  }
  ~Rogue() {
    stop_ = true;
    thread_.join();
  }
  /// What the coordinator should count of the forgeries written: the job entries of each sample
  /// its codec decodes, one for each it refuses (a sample whose cost cannot be).
  int64_t sent() const { return sent_; }

 private:
  /// A result for every job of t, each entry `entry` changes; the header from the arguments.
  template <typename F>
  void Send(const messages::TaskMessage& t, const std::string& run_id, uint64_t task_id,
            uint64_t spec_hash, F entry, bool decodable = true) {
    dds::Sample<dptune_v2_Result> r;
    (void)dds::CopyString(r->run_id, run_id, "run_id");
    (void)dds::CopyString(r->worker_id, t.worker_id, "worker_id");
    r->task_id = task_id;
    r->spec_hash = spec_hash;
    r->session = t.session;
    std::vector<dptune_v2_JobResult> entries(t.jobs.size());
    for (size_t i = 0; i < t.jobs.size(); ++i) {
      dptune_v2_JobResult& e = entries[i];
      e.job_id = t.jobs[i].job_id;
      e.attempt = t.jobs[i].attempt;
      e.status = dptune_v2_RESULT_OK;
      e.cost = e.ise = 1.0;
      const auto g = t.GainsOf(i);
      e.gains_hash = messages::GainsHash(g.data(), g.size());
      entry(e);
    }
    (void)dds::AssignSequence(r->results, std::span<const dptune_v2_JobResult>(entries),
                              dptune_v2_MAX_BATCH, "results");
    if (results_->Write(r.get()).ok()) sent_ += decodable ? static_cast<int64_t>(entries.size()) : 1;
  }

  void Forge(const messages::TaskMessage& t) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const uint64_t id = t.task_id, hash = t.spec_hash;
    auto same = [](dptune_v2_JobResult&) {};
    Send(t, run_id_, id, hash, [&](dptune_v2_JobResult& e) { e.cost = nan; }, false);  // cost
    Send(t, run_id_, id, hash, [](dptune_v2_JobResult& e) { e.cost = -1.0; }, false);  // cost
    Send(t, run_id_, id, hash, [](dptune_v2_JobResult& e) { e.gains_hash ^= 1; });   // gains_mismatch
    Send(t, run_id_, id, hash, [](dptune_v2_JobResult& e) { e.attempt += 7; });      // attempt
    // An out-of-enum status (checked by the codec too) cannot be sent from Cyclone: its
    // serialiser refuses the write, so that case is not forged here.
    Send(t, run_id_, id + 1000000000ull, hash, same);                               // unknown_task
    Send(t, run_id_, id, hash ^ 1, same);                                           // spec_hash
    Send(t, "another-run", id, hash, same);                                         // foreign_run
  }

  void Loop() {
    while (!stop_) {
      (void)waitset_->Wait(20ms);
      (void)tasks_->Take(
          [&](Expected<messages::TaskMessage> t, const dds::SampleMeta&) {
            if (t.ok()) Forge(*t);
          },
          [](const messages::TaskMessage::Key&, const dds::SampleMeta&) {});
    }
  }

  std::string run_id_;
  std::optional<dds::Participant> participant_;
  std::optional<messages::TopicOf<messages::TaskMessage>> task_topic_;
  std::optional<dds::Topic<dptune_v2_Result>> result_topic_;
  std::optional<dds::Subscriber> task_sub_;
  std::optional<dds::Publisher> result_pub_;
  std::optional<messages::TaskReader> tasks_;
  std::optional<dds::Writer<dptune_v2_Result>> results_;
  std::optional<dds::WaitSet> waitset_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> sent_{0};
};

TEST_F(DdsServiceTest, RogueResultsNeverReachTheSwarm) {
  const std::string config = SlowConfig(80);
  const std::string twin = InProcessTwin(config, "", "slow");
  const std::string out = Path("dds");
  const std::string run_id = "rogue-" + std::to_string(::getpid());
  StartWorker("r1");
  StartWorker("r2");
  Process& coordinator = StartCoordinator(run_id, config, out, 2, {}, /*quiet=*/false);
  ASSERT_TRUE(WaitForIterations(out, 3, coordinator)) << coordinator.Err();
  int64_t sent = 0;
  {
    Rogue rogue(tag_, run_id, {"r1", "r2"});
    ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
    sent = rogue.sent();
  }
  ExpectSameResult(out, twin);
  const auto stats = ReadJson(out + "/dds_stats.json");
  ASSERT_GT(sent, 0);
  for (const char* reason : {"cost", "gains_mismatch", "unknown_task", "attempt", "spec_hash",
                             "foreign_run"}) {
    EXPECT_GE(stats["dropped"].value(reason, 0), 1) << reason << ": " << stats.dump();
  }
  // Forged entries answering a task whose generation is over are counted as late, the others as
  // dropped (a sample its codec refuses as one entry); those of the last generation may arrive
  // after the coordinator stopped reading (7 forgeries of each of its 30 jobs).
  const int64_t seen = stats["dropped_total"].get<int64_t>() + stats["late"].get<int64_t>();
  EXPECT_LE(seen, sent) << stats.dump();
  EXPECT_GE(seen, sent - 7 * 30) << stats.dump();
  // The forgeries changed no decision: nothing was re-issued, no valid answer was a duplicate.
  EXPECT_EQ(stats["reissued"], 0) << stats.dump();
  EXPECT_EQ(stats["duplicates"], 0) << stats.dump();
  // Logged once per sender, not once per sample.
  const std::string err = coordinator.Err();
  size_t lines = 0;
  for (size_t at = err.find("dropped an invalid sample"); at != std::string::npos;
       at = err.find("dropped an invalid sample", at + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 1u) << err;
}

// One live coordinator per run id (issue 12, class 1). A second coordinator of a live run id is
// refused at start (exit 2, naming the first's pid), before its RunSpec could take the workers.
// And one that slipped past that look (here a forged RunSpec writer: newer, then withdrawn, as
// such a coordinator does when it ends) no longer leaves the first waiting forever: the first
// writes its RunSpec again and finishes with the undisturbed result.
TEST_F(DdsServiceTest, ASecondCoordinatorOfALiveRunIdIsRefusedAndAWithdrawnSpecIsWrittenAgain) {
  const std::string config = SlowConfig(60);
  const std::string twin = InProcessTwin(config, "", "slow");
  const std::string run_id = "claim-" + std::to_string(::getpid());
  StartWorker("c1");
  const std::string out = Path("dds");
  Process& first = StartCoordinator(run_id, config, out, 1);
  ASSERT_TRUE(WaitForIterations(out, 2, first)) << first.Err();

  Process& second = StartCoordinator(run_id, config, Path("second"), 1);
  EXPECT_EQ(second.Wait(30s), 2) << second.Err();
  EXPECT_NE(second.Err().find("run " + run_id + " is live on DDS domain 0: its coordinator is pid " +
                              std::to_string(first.pid()) + " on host "),
            std::string::npos)
      << second.Err();
  EXPECT_FALSE(fs::exists(Path("second") + "/checkpoint.textproto"));

  {
    dds::ParticipantOptions po;
    po.config = dds::LoopbackConfigXml(tag_);
    auto participant = dds::Participant::Create(po);
    ASSERT_TRUE(participant.ok()) << participant.status().message();
    auto topic = messages::CreateTopic<messages::RunSpecMessage>(*participant);
    auto subscriber = participant->CreateSubscriber();
    auto publisher = participant->CreatePublisher();
    ASSERT_TRUE(topic.ok() && subscriber.ok() && publisher.ok());
    auto reader = messages::RunSpecReader::Create(*subscriber, *topic, dds::RunSpecQos());
    auto writer = messages::RunSpecWriter::Create(*publisher, *topic, dds::RunSpecQos());
    ASSERT_TRUE(reader.ok() && writer.ok());
    std::optional<messages::RunSpecMessage> spec;
    for (int i = 0; i < 500 && !spec; ++i) {
      auto taken = reader->Take(
          [&](Expected<messages::RunSpecMessage> m, const dds::SampleMeta& meta) {
            if (m.ok() && meta.instance_state == dds::InstanceState::kAlive &&
                m->run_id == run_id) {
              spec = *m;
            }
          },
          [](const messages::RunSpecMessage::Key&, const dds::SampleMeta&) {});
      ASSERT_TRUE(taken.ok());
      std::this_thread::sleep_for(10ms);
    }
    ASSERT_TRUE(spec.has_value()) << "the first coordinator's RunSpec never arrived";
    messages::RunSpecMessage newer = *spec;
    newer.session = spec->session ^ 0x5a5a5a5a5a5a5a5aull;
    newer.created_unix_ms = spec->created_unix_ms + 1;
    ASSERT_TRUE(writer->Write(newer).ok());  // the worker leaves the first coordinator's session
    std::this_thread::sleep_for(1500ms);
    ASSERT_TRUE(writer->Dispose({run_id}).ok());  // and then has no spec of the run at all
  }
  ASSERT_EQ(first.Wait(kRunPatience), 0) << first.Err();
  EXPECT_NE(first.Err().find("no live worker"), std::string::npos)
      << "the first coordinator said nothing while its worker served another session:\n"
      << first.Err();
  ExpectSameResult(out, twin);
}

TEST_F(DdsServiceTest, BadInputExitsTwoAndBestWithoutRunsExitsOne) {
  EXPECT_EQ(RunDptune("coordinator --max-attempts 0").exit_code, 2);
  EXPECT_EQ(RunDptune("coordinator -c /nonexistent.textproto").exit_code, 2);
  EXPECT_EQ(RunDptune("coordinator --run-id 'a*b'").exit_code, 2);
  EXPECT_EQ(RunDptune("worker --threads 0").exit_code, 2);
  EXPECT_EQ(RunDptune("worker --name 'x[1]'").exit_code, 2);
  EXPECT_EQ(RunDptune("best --dir /nonexistent").exit_code, 2);
  EXPECT_EQ(RunDptune("status --domain 999").exit_code, 2);
  EXPECT_EQ(RunDptune("best --run-id nobody --timeout 0.5").exit_code, 1);
  for (const char* cmd : {"coordinator", "worker", "best", "status", "run"}) {
    const CliResult help = RunDptune(std::string(cmd) + " --help");
    EXPECT_EQ(help.exit_code, 0) << cmd;
    if (std::string(cmd) != "run") {
      EXPECT_NE(help.out.find("--domain"), std::string::npos) << cmd << ": " << help.out;
    }
  }
}

}  // namespace
}  // namespace dptune::testing
