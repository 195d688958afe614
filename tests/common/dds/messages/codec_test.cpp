// The codecs of common/dds/messages: every message survives Encode -> wire sample -> Decode
// unchanged, and Decode refuses each malformed field a sample from another implementation (or a
// forger) may carry, naming it. Encode refuses what Decode would.

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/dds/messages/legacy.hpp"
#include "common/dds/messages/limits.hpp"
#include "common/dds/messages/result.hpp"
#include "common/dds/messages/run_spec.hpp"
#include "common/dds/messages/run_status.hpp"
#include "common/dds/messages/task.hpp"
#include "common/dds/messages/traits.hpp"
#include "common/dds/messages/worker_status.hpp"
#include "common/dds/sample.hpp"

namespace dptune::messages {
namespace {

using ::testing::HasSubstr;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Encode into a wire sample, then Decode it back.
template <typename M>
Expected<M> RoundTrip(const M& m) {
  dds::Sample<typename Wire<M>::Type> wire;
  if (Status s = Encode(m, wire.get()); !s.ok()) return s;
  return Decode(wire.get());
}

TaskMessage SomeTask() {
  TaskMessage t;
  t.run_id = "run-1";
  t.worker_id = "w-1";
  t.task_id = 7;
  t.spec_hash = 0x1234;
  t.session = 0xc0ffee;
  t.dimension = 3;
  t.jobs = {{11, 0, 0, kInf}, {12, 2, 1, 17.5}};
  t.gains = {1.0, 2.0, 3.0, 0.001, 10.0, std::nextafter(4.0, 5.0)};
  return t;
}

ResultMessage SomeResult() {
  ResultMessage r;
  r.run_id = "run-1";
  r.worker_id = "w-1";
  r.task_id = 7;
  r.spec_hash = 0x1234;
  r.session = 0xc0ffee;
  r.detail = "";
  ResultMessage::Entry ok;
  ok.job_id = 11;
  ok.cost = ok.ise = 1003.284947;
  ok.iae = 1;
  ok.itae = 2;
  ok.effort = 3;
  ok.violation = 0.25;
  ok.rhs_evaluations = 6854;
  ok.elapsed_us = 480;
  ok.gains_hash = 99;
  ResultMessage::Entry failed;
  failed.job_id = 12;
  failed.attempt = 2;
  failed.status = JobStatus::kDiverged;
  failed.cost = kInf;
  ResultMessage::Entry pruned;
  pruned.job_id = 13;
  pruned.status = JobStatus::kPruned;
  pruned.cost = 17.5;
  r.results = {ok, failed, pruned};
  return r;
}

TEST(CodecTest, TaskRoundTripsBitForBit) {
  const TaskMessage t = SomeTask();
  auto back = RoundTrip(t);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->run_id, t.run_id);
  EXPECT_EQ(back->worker_id, t.worker_id);
  EXPECT_EQ(back->task_id, t.task_id);
  EXPECT_EQ(back->spec_hash, t.spec_hash);
  EXPECT_EQ(back->session, t.session);
  EXPECT_EQ(back->dimension, t.dimension);
  ASSERT_EQ(back->jobs.size(), 2u);
  EXPECT_EQ(back->jobs[1].job_id, 12u);
  EXPECT_EQ(back->jobs[1].attempt, 2u);
  EXPECT_EQ(back->jobs[1].scenario, 1u);
  EXPECT_EQ(back->jobs[1].cost_bound, 17.5);
  EXPECT_TRUE(std::isinf(back->jobs[0].cost_bound));
  ASSERT_EQ(back->gains.size(), t.gains.size());
  EXPECT_EQ(std::memcmp(back->gains.data(), t.gains.data(), t.gains.size() * sizeof(double)), 0);
  EXPECT_EQ(back->GainsOf(1)[2], t.gains[5]);
}

TEST(CodecTest, TaskRulesAreCheckedOnBothSides) {
  struct Case {
    const char* what;
    void (*mutate)(TaskMessage&);
    const char* message;
  };
  const Case cases[] = {
      {"empty run", [](TaskMessage& t) { t.run_id.clear(); }, "task run_id: empty"},
      {"empty worker", [](TaskMessage& t) { t.worker_id.clear(); }, "task worker_id: empty"},
      {"task 0", [](TaskMessage& t) { t.task_id = 0; }, "task task_id: 0"},
      {"session 0", [](TaskMessage& t) { t.session = 0; }, "task session: 0"},
      {"dimension 0", [](TaskMessage& t) { t.dimension = 0; }, "task dimension"},
      {"dimension 17", [](TaskMessage& t) { t.dimension = 17; }, "task dimension"},
      {"no jobs", [](TaskMessage& t) { t.jobs.clear(); }, "task jobs: 0 jobs"},
      {"short gains", [](TaskMessage& t) { t.gains.pop_back(); }, "task gains: 5 values"},
      {"nan gain", [](TaskMessage& t) { t.gains[4] = std::nan(""); }, "not finite"},
      {"job 0", [](TaskMessage& t) { t.jobs[0].job_id = 0; }, "task job_id: 0"},
      {"twice", [](TaskMessage& t) { t.jobs[1].job_id = 11; }, "appears twice"},
      {"nan bound", [](TaskMessage& t) { t.jobs[1].cost_bound = std::nan(""); }, "cost_bound"},
      {"negative bound", [](TaskMessage& t) { t.jobs[1].cost_bound = -1; }, "cost_bound"},
  };
  for (const Case& c : cases) {
    TaskMessage t = SomeTask();
    c.mutate(t);
    dds::Sample<dptune_v2_Task> wire;
    const Status s = Encode(t, wire.get());
    EXPECT_FALSE(s.ok()) << c.what;
    EXPECT_THAT(s.message(), HasSubstr(c.message)) << c.what;
  }
  TaskMessage many = SomeTask();
  many.jobs.clear();
  many.gains.clear();
  for (uint64_t i = 1; i <= kMaxBatch + 1; ++i) {
    many.jobs.push_back({i, 0, 0, kInf});
    many.gains.insert(many.gains.end(), {1.0, 2.0, 3.0});
  }
  dds::Sample<dptune_v2_Task> wire;
  EXPECT_THAT(Encode(many, wire.get()).message(), HasSubstr("65 jobs, allowed 1..64"));
}

TEST(CodecTest, TaskSamplesFromElsewhereAreRefused) {
  dds::Sample<dptune_v2_Task> wire;
  ASSERT_TRUE(Encode(SomeTask(), wire.get()).ok());
  // A run id without its NUL within the bound.
  std::memset(wire->run_id, 'x', sizeof wire->run_id);
  EXPECT_THAT(Decode(wire.get()).status().message(), HasSubstr("task run_id: no terminating NUL"));
  ASSERT_TRUE(Encode(SomeTask(), wire.get()).ok());
  // A length without a buffer, and a length beyond the bound.
  dds::Sample<dptune_v2_Task> broken;
  ASSERT_TRUE(Encode(SomeTask(), broken.get()).ok());
  double* gains = broken->gains._buffer;
  broken->gains._buffer = nullptr;
  EXPECT_THAT(Decode(broken.get()).status().message(), HasSubstr("without a buffer"));
  broken->gains._buffer = gains;
  const uint32_t length = broken->gains._length;
  broken->gains._length = dptune_v2_MAX_BATCH_GAINS + 1;
  EXPECT_THAT(Decode(broken.get()).status().message(), HasSubstr("exceed the bound"));
  broken->gains._length = length;
  EXPECT_TRUE(Decode(broken.get()).ok());
}

TEST(CodecTest, ResultRoundTripsEveryStatus) {
  ResultMessage r = SomeResult();
  ResultMessage::Entry error;
  error.job_id = 14;
  error.status = JobStatus::kError;
  error.cost = kInf;
  r.results.push_back(error);
  r.detail = "no RunSpec for run run-1";
  auto back = RoundTrip(r);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->results.size(), 4u);
  EXPECT_EQ(back->detail, r.detail);
  EXPECT_EQ(back->results[0].cost, r.results[0].cost);
  EXPECT_EQ(back->results[0].rhs_evaluations, 6854u);
  EXPECT_EQ(back->results[0].violation, 0.25);
  EXPECT_EQ(back->results[0].gains_hash, 99u);
  EXPECT_EQ(back->results[1].status, JobStatus::kDiverged);
  EXPECT_EQ(back->results[1].attempt, 2u);
  EXPECT_EQ(back->results[2].status, JobStatus::kPruned);
  EXPECT_EQ(back->results[3].status, JobStatus::kError);
}

TEST(CodecTest, ResultValuesMustFitTheirStatus) {
  struct Case {
    const char* what;
    void (*mutate)(ResultMessage&);
    const char* reason;
  };
  const Case cases[] = {
      {"ok nan", [](ResultMessage& r) { r.results[0].cost = std::nan(""); }, "cost"},
      {"ok negative", [](ResultMessage& r) { r.results[0].cost = -1; }, "cost"},
      {"ok inf effort", [](ResultMessage& r) { r.results[0].effort = kInf; }, "cost"},
      {"ok negative violation", [](ResultMessage& r) { r.results[0].violation = -1; }, "cost"},
      {"pruned nan violation",
       [](ResultMessage& r) { r.results[2].violation = std::nan(""); }, "cost"},
      {"failure finite", [](ResultMessage& r) { r.results[1].cost = 5; }, "cost"},
      {"pruned inf", [](ResultMessage& r) { r.results[2].cost = kInf; }, "cost"},
      {"job 0", [](ResultMessage& r) { r.results[0].job_id = 0; }, "malformed"},
      {"twice", [](ResultMessage& r) { r.results[1].job_id = 11; }, "malformed"},
      {"session 0", [](ResultMessage& r) { r.session = 0; }, "malformed"},
      {"no entries", [](ResultMessage& r) { r.results.clear(); }, "malformed"},
  };
  for (const Case& c : cases) {
    ResultMessage r = SomeResult();
    c.mutate(r);
    dds::Sample<dptune_v2_Result> wire;
    const Status s = Encode(r, wire.get());
    ASSERT_FALSE(s.ok()) << c.what;
    EXPECT_EQ(DecodeFailureReason(s), c.reason) << c.what << ": " << s.message();
  }
}

TEST(CodecTest, ResultStatusOutsideTheEnumIsReadAsItsInteger) {
  dds::Sample<dptune_v2_Result> wire;
  ASSERT_TRUE(Encode(SomeResult(), wire.get()).ok());
  const int32_t bogus = 77;
  std::memcpy(&wire->results._buffer[1].status, &bogus, sizeof bogus);
  auto decoded = Decode(wire.get());
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(DecodeFailureReason(decoded.status()), "status");
  EXPECT_THAT(decoded.status().message(), HasSubstr("77 is outside the ResultStatus enum"));
}

TEST(CodecTest, WorkerStatusRoundTripsAndIsChecked) {
  WorkerStatusMessage w;
  w.worker_id = "host-42";
  w.protocol = kProtocol;
  w.host = "host";
  w.pid = 42;
  w.threads = 8;
  w.slots = 128;
  w.busy = 3;
  w.jobs_done = 1000;
  w.state = WorkerState::kLeaving;
  w.updated_unix_ms = 123;
  w.ready_sessions = {1, 5, 0xffffffffffffffffull};
  auto back = RoundTrip(w);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->worker_id, w.worker_id);
  EXPECT_EQ(back->threads, 8u);
  EXPECT_EQ(back->slots, 128u);
  EXPECT_EQ(back->state, WorkerState::kLeaving);
  EXPECT_EQ(back->ready_sessions, w.ready_sessions);
  EXPECT_TRUE(back->Lists(5));
  EXPECT_FALSE(back->Lists(6));

  dds::Sample<dptune_v2_WorkerStatus> wire;
  for (auto [what, mutate, message] :
       std::initializer_list<std::tuple<const char*, void (*)(WorkerStatusMessage&), const char*>>{
           {"wildcard id", [](WorkerStatusMessage& m) { m.worker_id = "a*b"; }, "partition name"},
           {"no threads", [](WorkerStatusMessage& m) { m.threads = 0; }, "threads"},
           {"no slots", [](WorkerStatusMessage& m) { m.slots = 0; }, "slots"},
           {"session 0", [](WorkerStatusMessage& m) { m.ready_sessions = {0}; }, "session 0"}}) {
    WorkerStatusMessage bad = w;
    mutate(bad);
    EXPECT_THAT(Encode(bad, wire.get()).message(), HasSubstr(message)) << what;
  }
  ASSERT_TRUE(Encode(w, wire.get()).ok());
  const int32_t bogus = 9;
  std::memcpy(&wire->state, &bogus, sizeof bogus);
  EXPECT_THAT(Decode(wire.get()).status().message(), HasSubstr("outside the WorkerState enum"));
}

TEST(CodecTest, RunSpecRoundTripsItsConfigBytes) {
  RunSpecMessage s;
  s.run_id = "paper";
  s.protocol = kProtocol;
  s.spec_hash = 5;
  s.config = std::string("\0\x01\xff text", 8);
  s.created_unix_ms = 77;
  s.session = 9;
  auto back = RoundTrip(s);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->config, s.config);
  EXPECT_EQ(back->session, 9u);
  RunSpecMessage bad = s;
  bad.config.assign(kMaxConfig + 1, 'x');
  dds::Sample<dptune_v2_RunSpec> wire;
  EXPECT_THAT(Encode(bad, wire.get()).message(), HasSubstr("exceed the bound of 16384"));
  bad = s;
  bad.session = 0;
  EXPECT_THAT(Encode(bad, wire.get()).message(), HasSubstr("run_spec session: 0"));
}

TEST(CodecTest, RunStatusRoundTripsAndCutsWhatIsForPeople) {
  RunStatusMessage s;
  s.run_id = "paper";
  s.protocol = kProtocol;
  s.iteration = 3;
  s.max_iterations = 500;
  s.evaluations = 90;
  s.episodes = 270;
  s.cache_hits = 12;
  s.best_cost = kInf;
  s.gain_names = {"kq1", "kq2"};
  s.state = RunState::kInterrupted;
  s.stop_reason = std::string(300, 'r');
  s.host = "h";
  s.pid = 4;
  s.results_dir = "/results/paper";
  s.workers = {{"w-1", 60}, {"w-2", 30}};
  auto back = RoundTrip(s);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->state, RunState::kInterrupted);
  EXPECT_EQ(back->stop_reason.size(), kMaxText);
  EXPECT_TRUE(std::isinf(back->best_cost));
  EXPECT_EQ(back->gain_names, s.gain_names);
  EXPECT_EQ(back->episodes, 270u);
  EXPECT_EQ(back->results_dir, "/results/paper");
  EXPECT_EQ(back->workers, s.workers);
  dds::Sample<dptune_v2_RunStatus> wire;
  // More workers than a sample lists: the first kMaxRunWorkers (the publisher sorts, most first).
  RunStatusMessage many = s;
  many.workers.clear();
  for (size_t i = 0; i < kMaxRunWorkers + 3; ++i) many.workers.push_back({"w" + std::to_string(i), i});
  back = RoundTrip(many);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->workers.size(), kMaxRunWorkers);
  EXPECT_EQ(back->workers.back().worker_id, "w" + std::to_string(kMaxRunWorkers - 1));
  RunStatusMessage bad = s;
  bad.workers = {{"", 1}};
  EXPECT_THAT(Encode(bad, wire.get()).message(), HasSubstr("run_status workers: an empty worker id"));
  bad.workers = {{std::string(kMaxId + 1, 'w'), 1}};
  EXPECT_THAT(Encode(bad, wire.get()).message(), HasSubstr("allowed 63"));
  s.best_gains = {1.0};
  EXPECT_THAT(Encode(s, wire.get()).message(), HasSubstr("2 names for 1 gains"));
}

TEST(CodecTest, LegacyAnnouncementsDecodeTheirIdentity) {
  LegacyWorkerStatusMessage w{"old-worker", "old-host", 17};
  auto back = RoundTrip(w);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->worker_id, "old-worker");
  EXPECT_EQ(back->host, "old-host");
  EXPECT_EQ(back->pid, 17);
  EXPECT_THAT(VersionMismatch("worker old-worker", 1),
              HasSubstr("speaks dptune protocol 1 (dptune 0.1), this process protocol 2"));
}

TEST(CodecTest, GainsHashSeesEveryBit) {
  const double a[] = {1.0, 2.0, 3.0};
  double b[] = {1.0, 2.0, 3.0};
  EXPECT_EQ(GainsHash(a, 3), GainsHash(b, 3));
  b[2] = std::nextafter(3.0, 4.0);
  EXPECT_NE(GainsHash(a, 3), GainsHash(b, 3));
  const double negative_zero[] = {-0.0}, zero[] = {0.0};
  EXPECT_NE(GainsHash(negative_zero, 1), GainsHash(zero, 1));
  EXPECT_NE(GainsHash(a, 2), GainsHash(a, 3));
}

}  // namespace
}  // namespace dptune::messages
