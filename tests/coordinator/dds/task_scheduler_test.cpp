// The task scheduler's fault matrix with a fake clock (the time points are made up; nothing
// sleeps): every fault the process tests exercise (a worker killed mid-task, restarted, a late
// result after a re-issue, duplicates, another coordinator session, a slow worker past its
// deadline, failed writes, workers that answer wrongly) and the batching rule. After every case
// the counters' invariants hold (CheckInvariants).

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/dds/messages/limits.hpp"
#include "coordinator/dds/task_scheduler.hpp"

namespace dptune::scheduling {
namespace {

using namespace std::chrono_literals;
using messages::JobStatus;
using messages::ResultMessage;
using messages::TaskMessage;
using ::testing::HasSubstr;

constexpr uint64_t kSession = 0xabc;
const TimePoint kT0{};

TaskScheduler::Identity TestIdentity() { return {"run", 42, kSession, 2}; }

TaskScheduler::Options TestOptions() {
  TaskScheduler::Options o;
  o.max_attempts = 3;
  o.task_timeout = 0ns;
  o.min_task_timeout = 10s;
  return o;
}

std::vector<JobSpec> Jobs(size_t n) {
  std::vector<JobSpec> jobs;
  for (size_t i = 0; i < n; ++i) jobs.push_back({{1.0 + static_cast<double>(i), 0.5}, 0});
  return jobs;
}

/// What a well-behaved worker answers: cost = 100 + job index of the generation, the true hash.
ResultMessage Answer(const TaskMessage& t, uint64_t first_job_id_of_generation = 1,
                     uint64_t elapsed_us = 500) {
  ResultMessage r;
  r.run_id = t.run_id;
  r.worker_id = t.worker_id;
  r.task_id = t.task_id;
  r.spec_hash = t.spec_hash;
  r.session = t.session;
  for (size_t i = 0; i < t.jobs.size(); ++i) {
    ResultMessage::Entry e;
    e.job_id = t.jobs[i].job_id;
    e.attempt = t.jobs[i].attempt;
    e.cost = e.ise = 100.0 + static_cast<double>(t.jobs[i].job_id - first_job_id_of_generation);
    e.elapsed_us = elapsed_us;
    const auto g = t.GainsOf(i);
    e.gains_hash = messages::GainsHash(g.data(), g.size());
    r.results.push_back(e);
  }
  return r;
}

void CheckInvariants(const TaskScheduler& s) {
  const SchedulerStats& st = s.stats();
  EXPECT_EQ(st.tasks_issued, st.first_issues + st.reissued()) << "issued = first issues + reissues";
  EXPECT_EQ(st.answered,
            st.results_accepted + st.duplicates + st.late + st.error_answers + st.dropped_total())
      << "answered = accepted + duplicates + late + errors + dropped";
  int64_t by_worker = 0;
  for (const auto& [worker, count] : st.accepted_by_worker) by_worker += count;
  EXPECT_EQ(by_worker, st.results_accepted) << "accepted = the sum of each worker's share";
}

/// A scheduler and a recording send function.
struct Harness {
  TaskScheduler scheduler{TestIdentity(), TestOptions()};
  std::vector<TaskMessage> sent;
  std::map<std::string, bool> fail_writes;
  uint64_t base = 1;       // the current generation's first job id
  uint64_t next_base = 1;  // the next one's

  /// Starts a generation of n jobs (job ids are consecutive across generations).
  void Start(size_t n) {
    base = next_base;
    next_base += n;
    scheduler.StartGeneration(Jobs(n));
  }

  size_t Dispatch(TimePoint now) {
    return scheduler.Dispatch(now, [&](const TaskMessage& m) -> Status {
      if (fail_writes[m.worker_id]) return Unavailable("write failed");
      sent.push_back(m);
      return Status::Ok();
    });
  }
  std::vector<TaskMessage> SentTo(const std::string& worker) const {
    std::vector<TaskMessage> out;
    for (const TaskMessage& m : sent) {
      if (m.worker_id == worker) out.push_back(m);
    }
    return out;
  }
  /// Answers every task sent so far, in order, once; returns the drops.
  std::vector<Drop> AnswerAll(TimePoint now) {
    std::vector<Drop> drops;
    const std::vector<TaskMessage> out = std::move(sent);
    sent.clear();
    for (const TaskMessage& m : out) {
      auto d = scheduler.OnResult(Answer(m, base), now);
      drops.insert(drops.end(), d.begin(), d.end());
    }
    return drops;
  }
  /// Dispatches and answers until the generation is done (at most 100 rounds).
  void RunToCompletion(TimePoint now) {
    for (int round = 0; round < 100 && !scheduler.GenerationDone(); ++round) {
      Dispatch(now);
      AnswerAll(now);
    }
  }
};

std::vector<double> Costs(const std::vector<EpisodeOutcome>& results) {
  std::vector<double> c;
  for (const EpisodeOutcome& r : results) c.push_back(r.cost);
  return c;
}

/// The costs Answer gives a generation of n jobs (Answer counts from the generation's first id).
std::vector<double> Expected(size_t n) {
  std::vector<double> c;
  for (size_t i = 0; i < n; ++i) c.push_back(100.0 + static_cast<double>(i));
  return c;
}

TEST(TaskSchedulerTest, AGenerationCompletesInJobOrderWhateverTheWorkers) {
  for (int workers : {1, 2, 5}) {
    Harness h;
    for (int w = 0; w < workers; ++w) h.scheduler.SetWorker("w" + std::to_string(w), 1, 128);
    h.Start(30);
    h.RunToCompletion(kT0);
    ASSERT_TRUE(h.scheduler.GenerationDone()) << workers;
    EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(30)) << workers;
    EXPECT_EQ(h.scheduler.stats().results_accepted, 30);
    EXPECT_EQ(h.scheduler.stats().accepted_by_worker.size(), static_cast<size_t>(workers));
    EXPECT_EQ(h.scheduler.stats().first_issues, 30);
    EXPECT_EQ(h.scheduler.stats().reissued(), 0);
    CheckInvariants(h.scheduler);
  }
}

TEST(TaskSchedulerTest, TheFirstTasksAreSinglesThenBatchesFollowTheEpisodeCost) {
  Harness h;
  h.scheduler.SetWorker("w", 1, 128);
  h.Start(2000);
  ASSERT_EQ(h.Dispatch(kT0), 2u);  // cost unknown: two singles (two jobs per thread in flight)
  for (const TaskMessage& m : h.sent) EXPECT_EQ(m.jobs.size(), 1u);
  // Zero-cost episodes (1 us): full batches, two in flight.
  for (const TaskMessage& m : std::vector<TaskMessage>(h.sent)) {
    (void)h.scheduler.OnResult(Answer(m, 1, 1), kT0);
  }
  h.sent.clear();
  ASSERT_EQ(h.Dispatch(kT0), 2u);
  EXPECT_EQ(h.sent[0].jobs.size(), messages::kMaxBatch);
  EXPECT_EQ(h.sent[1].jobs.size(), messages::kMaxBatch);
  CheckInvariants(h.scheduler);
}

/// A scheduler that has seen one answer of `elapsed_us` (its mean job time).
TaskScheduler Learned(uint64_t elapsed_us) {
  TaskScheduler s(TestIdentity(), TestOptions());
  s.SetWorker("w", 1, 1024);
  s.StartGeneration(Jobs(1));
  TaskMessage t;
  (void)s.Dispatch(kT0, [&](const TaskMessage& m) {
    t = m;
    return Status::Ok();
  });
  (void)s.OnResult(Answer(t, 1, elapsed_us), kT0);
  return s;
}

TEST(TaskSchedulerTest, BatchingFollowsTheJobCost) {
  // Unknown cost: singles, two per thread, every thread.
  TaskScheduler unknown(TestIdentity(), TestOptions());
  EXPECT_EQ(unknown.BatchSize(1), 1u);
  EXPECT_EQ(unknown.TargetInFlight(1, 1024), 2u);
  EXPECT_EQ(unknown.ThreadsNeeded(1000, 32), 32u);

  // The paper's episodes (0.5 ms): 3 ms of work per thread per task (target_batch_time), two
  // tasks in hand.
  const TaskScheduler paper = Learned(500);
  EXPECT_DOUBLE_EQ(paper.mean_job_seconds(), 500e-6);
  EXPECT_EQ(paper.BatchSize(1), 6u);
  EXPECT_EQ(paper.BatchSize(8), 48u);
  EXPECT_EQ(paper.TargetInFlight(1, 1024), 12u);
  EXPECT_EQ(paper.TargetInFlight(8, 1024), 96u);
  EXPECT_EQ(paper.TargetInFlight(8, 10), 10u);  // the worker's slots bound it
  EXPECT_EQ(paper.ThreadsNeeded(30, 2), 2u);     // 15 ms of work: both threads
  EXPECT_EQ(paper.ThreadsNeeded(3, 16), 1u);     // 1.5 ms: one

  // Sea-state episodes (20 ms): singles, two per thread.
  const TaskScheduler sea = Learned(20000);
  EXPECT_EQ(sea.BatchSize(1), 1u);
  EXPECT_EQ(sea.BatchSize(32), 5u);  // 3 ms x 32 threads / 20 ms
  EXPECT_EQ(sea.TargetInFlight(1, 1024), 2u);
  EXPECT_EQ(sea.ThreadsNeeded(60, 32), 32u);

  // Zero-cost episodes (1 us, the clock's resolution): full batches, 1024 in hand, one thread.
  const TaskScheduler cheap = Learned(0);
  EXPECT_EQ(cheap.BatchSize(1), messages::kMaxBatch);
  EXPECT_EQ(cheap.TargetInFlight(1, 1024), 1024u);
  EXPECT_EQ(cheap.ThreadsNeeded(2000, 32), 1u);
}

TEST(TaskSchedulerTest, CheapWorkGoesToFewWorkersExpensiveWorkToAll) {
  for (const uint64_t elapsed_us : {1ull, 20000ull}) {
    Harness h;
    for (int w = 0; w < 32; ++w) h.scheduler.SetWorker("w" + std::to_string(100 + w), 1, 1024);
    h.Start(64);
    h.Dispatch(kT0);  // cost unknown: two singles to each of the 32
    EXPECT_EQ(h.sent.size(), 64u) << elapsed_us;
    for (const TaskMessage& m : std::vector<TaskMessage>(h.sent)) {
      (void)h.scheduler.OnResult(Answer(m, h.base, elapsed_us), kT0);
    }
    h.sent.clear();
    h.Start(2000);
    h.Dispatch(kT0);
    std::set<std::string> used;
    for (const TaskMessage& m : h.sent) used.insert(m.worker_id);
    if (elapsed_us == 1) {
      // 2 ms of work needs one thread: the first worker takes 1024 jobs (16 full tasks), the
      // rest follows as it answers.
      EXPECT_EQ(used, std::set<std::string>{"w100"});
      EXPECT_EQ(h.sent.size(), 16u);
    } else {
      EXPECT_EQ(used.size(), 32u) << "40 s of work: every worker";
    }
    h.RunToCompletion(kT0);
    EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(2000)) << elapsed_us;
    CheckInvariants(h.scheduler);
  }
}

/// Runs a generation of n jobs to completion, each task answered with elapsed_us(worker, n-th
/// answer): what the scheduler learns the job times from.
template <typename ElapsedUs>
void LearnFrom(Harness& h, size_t n, ElapsedUs elapsed_us) {
  h.Start(n);
  int answers = 0;
  for (int round = 0; round < 1000 && !h.scheduler.GenerationDone(); ++round) {
    h.Dispatch(kT0);
    const std::vector<TaskMessage> out = std::move(h.sent);
    h.sent.clear();
    for (const TaskMessage& m : out) {
      (void)h.scheduler.OnResult(Answer(m, h.base, elapsed_us(m.worker_id, answers++)), kT0);
    }
  }
  ASSERT_TRUE(h.scheduler.GenerationDone());
  (void)h.scheduler.TakeResults();
}

TEST(TaskSchedulerTest, UniformCheapGenerationsGoOutInOneRound) {
  // The paper's problem on `run -w 2`: 30 jobs of 0.5 ms that all take the same time. Each worker
  // gets its whole share (15 jobs, 7.5 ms) in one Task: nothing is left to balance, and the
  // batches that follow the answers (6 to a Task, 12 in hand) would cost 3 more round trips.
  Harness h;
  h.scheduler.SetWorker("a", 1, 1024);
  h.scheduler.SetWorker("b", 1, 1024);
  LearnFrom(h, 30, [](const std::string&, int) { return 500; });
  EXPECT_TRUE(h.scheduler.JobsUniform());
  EXPECT_DOUBLE_EQ(h.scheduler.job_time_dispersion(), 0.0);
  const int64_t rounds_before = h.scheduler.stats().one_round_dispatches;
  h.Start(30);
  ASSERT_EQ(h.Dispatch(kT0), 2u);
  EXPECT_EQ(h.SentTo("a").at(0).jobs.size(), 15u);
  EXPECT_EQ(h.SentTo("b").at(0).jobs.size(), 15u);
  EXPECT_EQ(h.scheduler.queued(), 0u);
  EXPECT_EQ(h.scheduler.stats().one_round_dispatches, rounds_before + 1);
  h.RunToCompletion(kT0);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(30));
  CheckInvariants(h.scheduler);

  // A share above max_batch goes in several full Tasks, all at once; the worker's slots bound it.
  Harness big;
  big.scheduler.SetWorker("a", 8, 100);
  LearnFrom(big, 40, [](const std::string&, int) { return 500; });
  big.Start(150);  // 75 ms of work on 8 threads: 9.4 ms each
  big.Dispatch(kT0);
  ASSERT_EQ(big.sent.size(), 2u);
  EXPECT_EQ(big.sent[0].jobs.size(), messages::kMaxBatch);
  EXPECT_EQ(big.sent[1].jobs.size(), 100u - messages::kMaxBatch);
  EXPECT_EQ(big.scheduler.queued(), 50u);
  big.RunToCompletion(kT0);
  EXPECT_EQ(Costs(big.scheduler.TakeResults()), Expected(150));
  CheckInvariants(big.scheduler);
}

TEST(TaskSchedulerTest, AWorkerWithRoomFirstTakesOnlyItsShareOfARound) {
  // 30 uniform jobs of 4 ms on two 1-thread workers: 60 ms per thread, so the generation starts
  // with singles, two in hand. Once the queue is short enough for one round, the worker that
  // answers first gets half of it, not all: the other one's part waits for it.
  Harness h;
  h.scheduler.SetWorker("a", 1, 1024);
  h.scheduler.SetWorker("b", 1, 1024);
  LearnFrom(h, 40, [](const std::string&, int) { return 4000; });
  h.Start(30);
  h.Dispatch(kT0);
  ASSERT_EQ(h.sent.size(), 4u);
  std::vector<TaskMessage> b_tasks = h.SentTo("b");  // b holds these to the end
  std::vector<TaskMessage> a_tasks = h.SentTo("a");
  h.sent.clear();
  while (h.scheduler.queued() > 2 * 12) {  // a answers until 12 jobs each are 48 ms
    ASSERT_FALSE(a_tasks.empty());
    (void)h.scheduler.OnResult(Answer(a_tasks.front(), h.base, 4000), kT0);
    a_tasks.erase(a_tasks.begin());
    h.Dispatch(kT0);
    for (const TaskMessage& m : h.sent) {
      ASSERT_EQ(m.worker_id, "a");
      a_tasks.push_back(m);
    }
    h.sent.clear();
  }
  const size_t queued = h.scheduler.queued();
  ASSERT_TRUE(h.scheduler.OneRound(queued, 2));
  (void)h.scheduler.OnResult(Answer(a_tasks.front(), h.base, 4000), kT0);
  h.Dispatch(kT0);
  size_t to_a = 0;
  for (const TaskMessage& m : h.sent) {
    EXPECT_EQ(m.worker_id, "a");
    to_a += m.jobs.size();
  }
  EXPECT_EQ(to_a, (queued + 1) / 2) << "a's half of the " << queued << " queued";
  EXPECT_EQ(h.scheduler.queued(), queued - to_a);
  a_tasks.erase(a_tasks.begin());  // answered above
  for (const auto* held : {&a_tasks, &b_tasks}) {
    for (const TaskMessage& m : *held) h.sent.push_back(m);
  }
  h.RunToCompletion(kT0);
  ASSERT_TRUE(h.scheduler.GenerationDone());
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(30));
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, JobsOfUnequalCostKeepBatchesThatFollowTheAnswers) {
  struct Case {
    const char* what;
    std::function<uint64_t(const std::string&, int)> elapsed_us;
  };
  const std::vector<Case> cases = {
      // Pruned episodes beside full ones: 0.2 and 0.8 ms in turn (dispersion 0.6).
      {"dispersed costs", [](const std::string&, int n) -> uint64_t { return n % 2 ? 800 : 200; }},
      // One worker half as fast as the other: a split by threads would wait for it.
      {"unequal workers",
       [](const std::string& w, int) -> uint64_t { return w == "a" ? 400 : 800; }},
  };
  for (const Case& c : cases) {
    Harness h;
    h.scheduler.SetWorker("a", 1, 1024);
    h.scheduler.SetWorker("b", 1, 1024);
    LearnFrom(h, 200, c.elapsed_us);
    EXPECT_FALSE(h.scheduler.JobsUniform()) << c.what;
    EXPECT_GT(h.scheduler.job_time_dispersion(), 0.25) << c.what;
    const int64_t rounds_before = h.scheduler.stats().one_round_dispatches;
    h.Start(30);
    h.Dispatch(kT0);
    for (const TaskMessage& m : h.sent) {
      EXPECT_LE(m.jobs.size(), h.scheduler.BatchSize(1)) << c.what;
    }
    EXPECT_GT(h.scheduler.queued(), 0u) << c.what << ": some work waits for the first answers";
    EXPECT_EQ(h.scheduler.stats().one_round_dispatches, rounds_before) << c.what;
    h.RunToCompletion(kT0);
    EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(30)) << c.what;
    CheckInvariants(h.scheduler);
  }
}

TEST(TaskSchedulerTest, OneRoundNeedsEnoughAnswersAndShortShares) {
  TaskScheduler::Options o = TestOptions();
  // Too few answers to know the spread: batches as before.
  Harness h;
  h.scheduler.SetWorker("a", 1, 1024);
  LearnFrom(h, o.min_dispersion_samples - 1, [](const std::string&, int) { return 500; });
  EXPECT_FALSE(h.scheduler.JobsUniform());
  EXPECT_FALSE(h.scheduler.OneRound(30, 2));
  LearnFrom(h, 1, [](const std::string&, int) { return 500; });
  EXPECT_TRUE(h.scheduler.JobsUniform());
  EXPECT_TRUE(h.scheduler.OneRound(30, 2));    // 7.5 ms per thread
  EXPECT_TRUE(h.scheduler.OneRound(200, 2));   // 50 ms: max_round_time
  EXPECT_FALSE(h.scheduler.OneRound(202, 2));  // 50.5 ms
  // Sea-state episodes of 20 ms, uniform: 30 of them on 2 threads are 300 ms each, too long to
  // hand out at once (a worker lost would take that much with it): singles, two in hand.
  Harness sea;
  sea.scheduler.SetWorker("a", 1, 1024);
  sea.scheduler.SetWorker("b", 1, 1024);
  LearnFrom(sea, 40, [](const std::string&, int) { return 20000; });
  EXPECT_TRUE(sea.scheduler.JobsUniform());
  sea.Start(30);
  sea.Dispatch(kT0);
  EXPECT_EQ(sea.sent.size(), 4u);
  for (const TaskMessage& m : sea.sent) EXPECT_EQ(m.jobs.size(), 1u);
}

TEST(TaskSchedulerTest, MaxBatchOneSendsSingles) {
  TaskScheduler::Options o = TestOptions();
  o.max_batch = 1;
  TaskScheduler s(TestIdentity(), o);
  s.SetWorker("w", 4, 128);
  s.StartGeneration(Jobs(10));
  size_t tasks = 0;
  while (!s.GenerationDone()) {
    std::vector<TaskMessage> out;
    tasks += s.Dispatch(kT0, [&](const TaskMessage& m) {
      out.push_back(m);
      return Status::Ok();
    });
    for (const TaskMessage& m : out) {
      EXPECT_EQ(m.jobs.size(), 1u);
      (void)s.OnResult(Answer(m, 1, 1), kT0);
    }
  }
  EXPECT_EQ(tasks, 10u);
  EXPECT_EQ(s.stats().batches_issued, 10);
}

TEST(TaskSchedulerTest, AWorkerKilledMidTaskHasItsJobsReissuedElsewhere) {
  Harness h;
  h.scheduler.SetWorker("a", 1, 128);
  h.scheduler.SetWorker("b", 1, 128);
  h.Start(4);
  h.Dispatch(kT0);
  const size_t held = h.SentTo("b").size();
  ASSERT_GT(held, 0u);
  // b dies holding its tasks: they are re-issued to a at once, attempt 1.
  std::vector<TaskMessage> to_a = h.SentTo("a");
  h.sent.clear();
  EXPECT_EQ(h.scheduler.RemoveWorker("b"), held);
  for (const TaskMessage& m : to_a) (void)h.scheduler.OnResult(Answer(m), kT0);
  h.RunToCompletion(kT0);
  EXPECT_TRUE(h.scheduler.GenerationDone());
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(4));
  EXPECT_EQ(h.scheduler.stats().reissued_lost, static_cast<int64_t>(held));
  EXPECT_EQ(h.scheduler.stats().reissued_deadline, 0);
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, AWorkerRestartedUnderItsNameGetsTheLostJobsAgain) {
  Harness h;
  h.scheduler.SetWorker("w", 1, 128);
  h.Start(2);
  h.Dispatch(kT0);
  ASSERT_EQ(h.sent.size(), 2u);
  h.sent.clear();
  // The registry saw the old process fall silent: lost; the new one joins under the same name.
  h.scheduler.RemoveWorker("w");
  h.scheduler.SetWorker("w", 1, 128);
  h.RunToCompletion(kT0);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(2));
  EXPECT_EQ(h.scheduler.stats().reissued_lost, 2);
  for (const auto& [reason, n] : h.scheduler.stats().dropped) ADD_FAILURE() << reason << " " << n;
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, ASlowWorkerPastItsDeadlineIsReissuedAndItsLateAnswerWinsIfFirst) {
  Harness h;
  h.scheduler.SetWorker("slow", 1, 128);
  h.Start(1);
  h.Dispatch(kT0);
  ASSERT_EQ(h.sent.size(), 1u);
  const TaskMessage first = h.sent[0];
  h.sent.clear();
  EXPECT_TRUE(h.scheduler.Tick(kT0 + 9s).empty());  // the deadline is 10 s (min_task_timeout)
  ASSERT_EQ(h.scheduler.NextDeadline(), kT0 + 10s);
  const auto expired = h.scheduler.Tick(kT0 + 10s);
  ASSERT_EQ(expired.size(), 1u);
  EXPECT_EQ(expired[0].worker, "slow");
  // Re-issued (attempt 1), to the only worker there is.
  h.Dispatch(kT0 + 10s);
  ASSERT_EQ(h.sent.size(), 1u);
  EXPECT_EQ(h.sent[0].jobs[0].attempt, 1u);
  // The first attempt's answer arrives late: valid, first, it wins; the re-issue's is a duplicate.
  EXPECT_TRUE(h.scheduler.OnResult(Answer(first), kT0 + 11s).empty());
  EXPECT_TRUE(h.scheduler.GenerationDone());
  EXPECT_TRUE(h.AnswerAll(kT0 + 12s).empty());
  EXPECT_EQ(h.scheduler.stats().duplicates, 1);
  EXPECT_EQ(h.scheduler.stats().reissued_deadline, 1);
  EXPECT_EQ(h.scheduler.stats().accepted_by_worker.at("slow"), 1) << "the duplicate is not counted";
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(1));
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, AFixedTaskTimeoutIsUsedAsGiven) {
  TaskScheduler::Options o = TestOptions();
  o.task_timeout = 1ms;
  TaskScheduler s(TestIdentity(), o);
  s.SetWorker("w", 1, 128);
  s.StartGeneration(Jobs(1));
  (void)s.Dispatch(kT0, [](const TaskMessage&) { return Status::Ok(); });
  EXPECT_EQ(s.NextDeadline(), kT0 + 1ms);
}

TEST(TaskSchedulerTest, AnswersOfAnEarlierGenerationAreLateAndKeepTheirWorkerBusyUntilThen) {
  Harness h;
  h.scheduler.SetWorker("a", 1, 2);
  h.Start(1);
  h.Dispatch(kT0);
  const TaskMessage stuck = h.sent[0];
  h.sent.clear();
  h.scheduler.Tick(kT0 + 10s);  // expired: re-issued, and answered
  h.Dispatch(kT0 + 10s);
  h.AnswerAll(kT0 + 10s);
  ASSERT_TRUE(h.scheduler.GenerationDone());
  h.Start(3);
  h.Dispatch(kT0 + 11s);
  // The answer of the first generation's expired task: late, whatever it says.
  EXPECT_TRUE(h.scheduler.OnResult(Answer(stuck), kT0 + 12s).empty());
  EXPECT_EQ(h.scheduler.stats().late, 1);
  h.RunToCompletion(kT0 + 12s);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(3));
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, AnExpiredTaskFreesItsWorkerForTheNextGeneration) {
  Harness h;
  h.scheduler.SetWorker("a", 1, 1);  // one job in hand at a time
  h.scheduler.SetWorker("b", 1, 1);
  h.Start(2);
  h.Dispatch(kT0);
  ASSERT_EQ(h.SentTo("a").size(), 1u);
  ASSERT_EQ(h.SentTo("b").size(), 1u);
  (void)h.scheduler.OnResult(Answer(h.SentTo("a")[0]), kT0);
  h.sent.clear();
  // b never answers: past its deadline its job goes to a.
  EXPECT_EQ(h.scheduler.InFlight("b"), 1u);
  ASSERT_EQ(h.scheduler.Tick(kT0 + 10s).size(), 1u);
  EXPECT_EQ(h.scheduler.InFlight("b"), 0u);
  h.Dispatch(kT0 + 10s);
  ASSERT_EQ(h.sent.size(), 1u);  // the re-issue, to a (b is free too, but comes second)
  h.AnswerAll(kT0 + 10s);
  ASSERT_TRUE(h.scheduler.GenerationDone());
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(2));
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, DuplicatesAreCountedOnceAndChangeNothing) {
  Harness h;
  h.scheduler.SetWorker("w", 1, 128);
  h.Start(2);
  h.Dispatch(kT0);
  const std::vector<TaskMessage> out = h.sent;
  for (const TaskMessage& m : out) (void)h.scheduler.OnResult(Answer(m), kT0);
  ResultMessage again = Answer(out[0]);
  again.results[0].cost = 5;  // a second answer of a done job: counted, ignored
  (void)h.scheduler.OnResult(again, kT0);
  EXPECT_EQ(h.scheduler.stats().duplicates, 1);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(2));
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, AnswersThatDoNotMatchATaskAreDroppedWithTheirReason) {
  Harness h;
  h.scheduler.SetWorker("w", 1, 128);
  h.scheduler.SetWorker("x", 1, 128);
  h.Start(4);
  h.Dispatch(kT0);
  const TaskMessage t = h.SentTo("w")[0];
  const size_t in_flight = h.scheduler.InFlight("w");
  struct Case {
    const char* reason;
    void (*mutate)(ResultMessage&);
  };
  const Case cases[] = {
      {"foreign_run", [](ResultMessage& r) { r.run_id = "another-run"; }},
      {"spec_hash", [](ResultMessage& r) { r.spec_hash ^= 1; }},
      {"session", [](ResultMessage& r) { r.session = 0xdead; }},
      {"unknown_task", [](ResultMessage& r) { r.task_id += 1000000; }},
      {"worker", [](ResultMessage& r) { r.worker_id = "x"; }},
      {"attempt", [](ResultMessage& r) { r.results[0].attempt = 7; }},
      {"gains_mismatch", [](ResultMessage& r) { r.results[0].gains_hash ^= 1; }},
      {"status", [](ResultMessage& r) {
         r.results[0].status = JobStatus::kPruned;  // pruned, but the job had no bound
       }},
  };
  for (const Case& c : cases) {
    ResultMessage r = Answer(t);
    c.mutate(r);
    const auto drops = h.scheduler.OnResult(r, kT0);
    ASSERT_EQ(drops.size(), 1u) << c.reason;
    EXPECT_EQ(drops[0].reason, c.reason);
    EXPECT_EQ(h.scheduler.stats().dropped.at(c.reason), 1) << c.reason;
  }
  h.scheduler.OnUndecodable("cost");
  EXPECT_EQ(h.scheduler.stats().dropped.at("cost"), 1);
  EXPECT_EQ(h.scheduler.stats().results_accepted, 0);
  // The forgeries changed nothing: the task is still open, nothing was re-issued, and the real
  // answers complete the generation.
  EXPECT_EQ(h.scheduler.InFlight("w"), in_flight);
  h.RunToCompletion(kT0);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(4));
  EXPECT_EQ(h.scheduler.stats().reissued(), 0);
  CheckInvariants(h.scheduler);
}

// Exact pruning over DDS: a pruned answer must have reached its job's bound on the bounded
// integral; one below it is dropped (`cost`), one at or above it is the job's result.
TEST(TaskSchedulerTest, APrunedAnswerCountsOnlyAtOrAboveItsBound) {
  Harness h;
  h.scheduler.SetWorker("w", 1, 128);
  std::vector<JobSpec> jobs = Jobs(1);
  jobs[0].cost_bound = 150.0;
  jobs[0].bound_on = sim::CostIntegral::kAbsoluteError;
  h.scheduler.StartGeneration(std::move(jobs));
  ASSERT_EQ(h.Dispatch(kT0), 1u);
  EXPECT_EQ(h.sent[0].jobs[0].cost_bound, 150.0);
  ResultMessage r = Answer(h.sent[0]);
  r.results[0].status = JobStatus::kPruned;
  r.results[0].iae = 149.0;  // below the bound of its integral (its ISE, 100, does not count)
  const auto drops = h.scheduler.OnResult(r, kT0);
  ASSERT_EQ(drops.size(), 1u);
  EXPECT_EQ(drops[0].reason, "cost");
  EXPECT_FALSE(h.scheduler.GenerationDone());
  r.results[0].iae = 150.0;
  EXPECT_TRUE(h.scheduler.OnResult(r, kT0).empty());
  ASSERT_TRUE(h.scheduler.GenerationDone());
  const auto results = h.scheduler.TakeResults();
  EXPECT_EQ(results[0].status, sim::EpisodeStatus::kPruned);
  EXPECT_EQ(results[0].iae, 150.0);
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, AnErrorAnswerIsReissuedUntilMaxAttemptsThenTheRunFails) {
  Harness h;
  h.scheduler.SetWorker("w", 1, 128);
  h.Start(1);
  for (int attempt = 0; attempt < 3; ++attempt) {
    ASSERT_EQ(h.Dispatch(kT0), 1u) << attempt;
    ResultMessage r = Answer(h.sent.back());
    r.results[0].status = JobStatus::kError;
    r.results[0].cost = std::numeric_limits<double>::infinity();
    r.detail = "no RunSpec for run run";
    (void)h.scheduler.OnResult(r, kT0);
  }
  ASSERT_TRUE(h.scheduler.failure().has_value());
  EXPECT_THAT(h.scheduler.failure()->message(),
              HasSubstr("failed 3 attempts (--max-attempts): w: no RunSpec for run run"));
  EXPECT_EQ(h.scheduler.stats().error_answers, 3);
  EXPECT_EQ(h.scheduler.stats().reissued_error, 2);
  EXPECT_EQ(h.Dispatch(kT0), 0u);  // nothing more goes out
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, AFailedWriteRequeuesAtTheHeadAndTriesTheOtherWorkers) {
  Harness h;
  h.scheduler.SetWorker("a", 1, 128);
  h.scheduler.SetWorker("b", 1, 128);
  h.fail_writes["a"] = true;
  h.Start(3);
  h.Dispatch(kT0);
  EXPECT_TRUE(h.SentTo("a").empty());
  EXPECT_FALSE(h.SentTo("b").empty());
  EXPECT_GE(h.scheduler.stats().write_errors, 1);
  // Failed writes were never issued: no attempt number was used up.
  for (const TaskMessage& m : h.sent) {
    for (const auto& j : m.jobs) EXPECT_EQ(j.attempt, 0u);
  }
  h.fail_writes["a"] = false;
  h.RunToCompletion(kT0);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(3));
  EXPECT_EQ(h.scheduler.stats().tasks_issued, 3);
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, APausedWorkerFinishesWhatItHoldsAndGetsNothingNew) {
  Harness h;
  h.scheduler.SetWorker("a", 1, 128);
  h.Start(6);
  h.Dispatch(kT0);
  const size_t before = h.sent.size();
  h.scheduler.PauseWorker("a");  // leaving
  EXPECT_EQ(h.scheduler.AcceptingWorkers(), 0);
  h.AnswerAll(kT0);
  EXPECT_EQ(h.Dispatch(kT0), 0u);
  EXPECT_TRUE(h.scheduler.Stuck());
  EXPECT_GT(before, 0u);
  h.scheduler.SetWorker("b", 1, 128);
  h.RunToCompletion(kT0);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(6));
  EXPECT_EQ(h.scheduler.stats().reissued(), 0);
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, AnAnswerLeavingJobsOutHasThemReissued) {
  Harness h;
  h.scheduler.SetWorker("w", 1, 128);
  h.Start(8);
  // Two singles first (cost unknown), answered at 1 us: the rest goes out as one batch of 6.
  ASSERT_EQ(h.Dispatch(kT0), 2u);
  for (const TaskMessage& m : std::vector<TaskMessage>(h.sent)) {
    (void)h.scheduler.OnResult(Answer(m, 1, 1), kT0);
  }
  h.sent.clear();
  ASSERT_EQ(h.Dispatch(kT0), 1u);
  ASSERT_EQ(h.sent[0].jobs.size(), 6u);
  ResultMessage partial = Answer(h.sent[0], 1, 1);
  partial.results.resize(1);
  h.sent.clear();
  EXPECT_TRUE(h.scheduler.OnResult(partial, kT0).empty());
  EXPECT_EQ(h.scheduler.queued(), 5u);
  h.RunToCompletion(kT0);
  EXPECT_EQ(Costs(h.scheduler.TakeResults()), Expected(8));
  EXPECT_EQ(h.scheduler.stats().reissued_error, 5);
  CheckInvariants(h.scheduler);
}

TEST(TaskSchedulerTest, OptionsAreValidated) {
  TaskScheduler::Options o;
  o.max_attempts = 0;
  EXPECT_THAT(o.Validate().message(), HasSubstr("--max-attempts = 0"));
  o = {};
  o.max_batch = 65;
  EXPECT_THAT(o.Validate().message(), HasSubstr("max batch = 65: must be in [1, 64]"));
  o = {};
  o.uniform_dispersion = -0.1;
  EXPECT_THAT(o.Validate().message(), HasSubstr("uniform dispersion"));
  o = {};
  o.min_dispersion_samples = 0;
  EXPECT_THAT(o.Validate().message(), HasSubstr("min dispersion samples = 0"));
  o = {};
  o.max_round_time = -1ns;
  EXPECT_THAT(o.Validate().message(), HasSubstr("max round time"));
  o = {};
  EXPECT_TRUE(o.Validate().ok());
}

}  // namespace
}  // namespace dptune::scheduling
