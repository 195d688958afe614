// Cyclone DDS adapters on loopback: round trips, partitions, durability, liveliness, bounds.
// Every test uses a Discovery/Tag and topic names containing the pid, so parallel ctest runs of
// this binary never see each other. The adapters are exercised with the frozen protocol-1 types
// (idl/dptune_v1.idl): a fixed set of real idlc types with keys, bounded strings, sequences and
// enums; the protocol-2 codecs have tests of their own (tests/common/dds/messages).

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/dds/config.hpp"
#include "common/dds/messages/traits.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/reader.hpp"
#include "common/dds/sample.hpp"
#include "common/dds/topic.hpp"
#include "common/dds/waitset.hpp"
#include "common/dds/writer.hpp"
#include "tests/support/must.hpp"

extern char** environ;

namespace dptune::dds {
namespace {

using namespace std::chrono_literals;

using TaskTopic = Topic<dptune_dds_Task>;
using ResultTopic = Topic<dptune_dds_Result>;
using WorkerStatusTopic = Topic<dptune_dds_WorkerStatus>;
using RunSpecTopic = Topic<dptune_dds_RunSpec>;
using RunStatusTopic = Topic<dptune_dds_RunStatus>;

// Generous bound for anything that should take milliseconds on loopback (discovery, delivery).
constexpr auto kPatience = 10s;

uint32_t BaseDomain() { return static_cast<uint32_t>(getpid()) % 200; }
std::string Tag() { return "dptune-test-" + std::to_string(getpid()); }
std::string Unique(const std::string& name) { return name + "_" + std::to_string(getpid()); }

#define ASSERT_OK(expr)                                    \
  do {                                                     \
    const ::dptune::Status s_ = (expr);                    \
    ASSERT_TRUE(s_.ok()) << #expr << ": " << s_.message(); \
  } while (false)

#define MUST(expr) ::dptune::testing::Must((expr), #expr)

Participant MakeParticipant(uint32_t domain) {
  ParticipantOptions o;
  o.domain_id = domain;
  o.config = LoopbackConfigXml(Tag());
  return MUST(Participant::Create(o));
}

/// Takes from reader until pred() holds or kPatience passes; calls on_sample / on_instance.
template <typename T>
bool TakeUntil(const Participant& p, const Reader<T>& reader, const std::function<bool()>& pred,
               const std::function<void(const T&, const SampleMeta&)>& on_sample,
               const std::function<void(const T&, const SampleMeta&)>& on_instance = nullptr) {
  auto ws = MUST(WaitSet::Create(p));
  EXPECT_TRUE(ws.AttachReader(reader, 1).ok());
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    auto fired = ws.Wait(100ms);
    EXPECT_TRUE(fired.ok()) << fired.status().message();
    auto n = reader.Take(on_sample, [&](const T& key, const SampleMeta& meta) {
      if (on_instance) on_instance(key, meta);
    });
    EXPECT_TRUE(n.ok()) << n.status().message();
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Child process for the liveliness test: started by re-executing this binary with
// DPTUNE_DDS_TEST_CHILD set; it publishes a WorkerStatus and idles until killed. It runs from a
// static initialiser, before GoogleTest's main.

int RunChildIfRequested() {
  const char* worker = std::getenv("DPTUNE_DDS_TEST_CHILD");
  if (worker == nullptr) return 0;
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "child: %s\n", s.message().c_str());
    std::_Exit(3);
  };
  ParticipantOptions o;
  o.domain_id = static_cast<uint32_t>(std::atoi(std::getenv("DPTUNE_DDS_TEST_DOMAIN")));
  o.config = LoopbackConfigXml(std::getenv("DPTUNE_DDS_TEST_TAG"));
  auto p = Participant::Create(o);
  if (!p.ok()) fail(p.status());
  auto topic = WorkerStatusTopic::Create(*p, std::getenv("DPTUNE_DDS_TEST_TOPIC"));
  if (!topic.ok()) fail(topic.status());
  auto pub = p->CreatePublisher();
  if (!pub.ok()) fail(pub.status());
  auto w = Writer<dptune_dds_WorkerStatus>::Create(*pub, *topic, WorkerStatusWriterQos());
  if (!w.ok()) fail(w.status());
  Sample<dptune_dds_WorkerStatus> s;
  if (Status st = CopyString(s->worker_id, worker, "worker_id"); !st.ok()) fail(st);
  if (Status st = CopyString(s->host, "child-host", "host"); !st.ok()) fail(st);
  s->pid = static_cast<int32_t>(getpid());
  s->slots = 2;
  s->state = dptune_dds_WORKER_IDLE;
  for (;;) {  // rewrite every lease/2, as workers do
    if (Status st = w->Write(s.get()); !st.ok()) fail(st);
    std::this_thread::sleep_for(500ms);
  }
}

// Child process for the discovery test: DPTUNE_DDS_TEST_SIBLING=<worker id> and
// DPTUNE_DDS_TEST_ANNOUNCE=0/1 (LocalWorkerConfigXml, or LoopbackConfigXml which announces). It
// reads the WorkerStatus topic and publishes its own every 200 ms, with host = "saw <n>": the
// number of other workers whose status it has seen.
int RunSiblingIfRequested() {
  const char* worker = std::getenv("DPTUNE_DDS_TEST_SIBLING");
  if (worker == nullptr) return 0;
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "sibling: %s\n", s.message().c_str());
    std::_Exit(3);
  };
  const std::string tag = std::getenv("DPTUNE_DDS_TEST_TAG");
  ParticipantOptions o;
  o.domain_id = static_cast<uint32_t>(std::atoi(std::getenv("DPTUNE_DDS_TEST_DOMAIN")));
  o.config = std::string(std::getenv("DPTUNE_DDS_TEST_ANNOUNCE")) == "1" ? LoopbackConfigXml(tag)
                                                                          : LocalWorkerConfigXml(tag);
  auto p = Participant::Create(o);
  if (!p.ok()) fail(p.status());
  auto topic = WorkerStatusTopic::Create(*p, std::getenv("DPTUNE_DDS_TEST_TOPIC"));
  if (!topic.ok()) fail(topic.status());
  auto pub = p->CreatePublisher();
  auto sub = p->CreateSubscriber();
  if (!pub.ok()) fail(pub.status());
  if (!sub.ok()) fail(sub.status());
  auto w = Writer<dptune_dds_WorkerStatus>::Create(*pub, *topic, WorkerStatusWriterQos());
  if (!w.ok()) fail(w.status());
  auto r = Reader<dptune_dds_WorkerStatus>::Create(*sub, *topic, WorkerStatusReaderQos());
  if (!r.ok()) fail(r.status());
  std::vector<std::string> seen;
  for (;;) {
    auto n = r->Take(
        [&](const dptune_dds_WorkerStatus& x, const SampleMeta&) {
          const std::string id = ToString(x.worker_id);
          if (id != worker && std::find(seen.begin(), seen.end(), id) == seen.end()) {
            seen.push_back(id);
          }
        },
        [](const dptune_dds_WorkerStatus&, const SampleMeta&) {});
    if (!n.ok()) fail(n.status());
    Sample<dptune_dds_WorkerStatus> s;
    if (Status st = CopyString(s->worker_id, worker, "worker_id"); !st.ok()) fail(st);
    const std::string saw = "saw " + std::to_string(seen.size());
    if (Status st = CopyString(s->host, saw, "host"); !st.ok()) fail(st);
    s->pid = static_cast<int32_t>(getpid());
    s->slots = 1;
    s->state = dptune_dds_WORKER_IDLE;
    if (Status st = w->Write(s.get()); !st.ok()) fail(st);
    std::this_thread::sleep_for(200ms);
  }
}

[[maybe_unused]] const int kSiblingMode = RunSiblingIfRequested();

[[maybe_unused]] const int kChildMode = RunChildIfRequested();

// Starts this test binary again as a child process with `extra` added to the environment (the
// child modes above pick it up); -1 when it cannot be started.
pid_t SpawnSelf(const std::vector<std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
  env.insert(env.end(), extra.begin(), extra.end());
  std::vector<char*> envp;
  for (auto& s : env) envp.push_back(s.data());
  envp.push_back(nullptr);
  char self[] = "/proc/self/exe";
  char* argv[] = {self, nullptr};
  pid_t child = -1;
  if (posix_spawn(&child, "/proc/self/exe", nullptr, nullptr, argv, envp.data()) != 0) return -1;
  return child;
}

// ---------------------------------------------------------------------------------------------

TEST(DdsAdapterTest, RoundTripOfEveryTopicType) {
  const uint32_t domain = BaseDomain();
  Participant pw = MakeParticipant(domain);
  Participant pr = MakeParticipant(domain);
  auto pub = MUST(pw.CreatePublisher());
  auto sub = MUST(pr.CreateSubscriber());

  // Task
  {
    auto tw = MUST(TaskTopic::Create(pw, Unique("rt_Task")));
    auto tr = MUST(TaskTopic::Create(pr, Unique("rt_Task")));
    auto w = MUST(Writer<dptune_dds_Task>::Create(pub, tw, TaskWriterQos()));
    auto r = MUST(Reader<dptune_dds_Task>::Create(sub, tr, TaskReaderQos()));
    ASSERT_OK(w.WaitForReaders(1, kPatience));
    Sample<dptune_dds_Task> t;
    ASSERT_OK(CopyString(t->run_id, "run-1", "run_id"));
    ASSERT_OK(CopyString(t->worker_id, "w-7", "worker_id"));
    t->task_id = 42;
    t->spec_hash = 0xfeedbeefcafe1234ULL;
    t->iteration = 3;
    t->particle = 9;
    t->attempt = 1;
    t->seed = 123456789012345ULL;
    const std::vector<double> gains = {0.5, 1e-9, -3.25, 1e6};
    ASSERT_OK(AssignSequence(t->gains, gains, dptune_dds_MAX_GAINS, "gains"));
    ASSERT_OK(w.Write(t.get()));
    int got = 0;
    ASSERT_TRUE(TakeUntil<dptune_dds_Task>(
        pr, r, [&] { return got == 1; }, [&](const dptune_dds_Task& s, const SampleMeta&) {
          ++got;
          EXPECT_EQ(ToString(s.run_id), "run-1");
          EXPECT_EQ(ToString(s.worker_id), "w-7");
          EXPECT_EQ(s.task_id, 42u);
          EXPECT_EQ(s.spec_hash, 0xfeedbeefcafe1234ULL);
          EXPECT_EQ(s.iteration, 3u);
          EXPECT_EQ(s.particle, 9u);
          EXPECT_EQ(s.attempt, 1u);
          EXPECT_EQ(s.seed, 123456789012345ULL);
          auto v = SequenceToVector(s.gains, dptune_dds_MAX_GAINS, "gains");
          ASSERT_TRUE(v.ok());
          EXPECT_EQ(*v, gains);  // bit-exact: doubles travel unchanged
        }));
  }
  // Result
  {
    auto tw = MUST(ResultTopic::Create(pw, Unique("rt_Result")));
    auto tr = MUST(ResultTopic::Create(pr, Unique("rt_Result")));
    auto w = MUST(Writer<dptune_dds_Result>::Create(pub, tw, ResultWriterQos()));
    auto r = MUST(Reader<dptune_dds_Result>::Create(sub, tr, ResultReaderQos()));
    ASSERT_OK(w.WaitForReaders(1, kPatience));
    Sample<dptune_dds_Result> s;
    ASSERT_OK(CopyString(s->run_id, "run-1", "run_id"));
    ASSERT_OK(CopyString(s->worker_id, "w-7", "worker_id"));
    ASSERT_OK(CopyString(s->detail, "step size underflow at t=12.5", "detail"));
    s->task_id = 42;
    s->spec_hash = 99;
    s->attempt = 2;
    s->status = dptune_dds_RESULT_STEP_UNDERFLOW;
    s->cost = 1.0 / 3.0;
    s->ise = 2.5;
    s->iae = 3.5;
    s->itae = 4.5;
    s->effort = 5.5;
    s->rhs_evaluations = 1ULL << 40;
    s->elapsed_us = 777;
    ASSERT_OK(w.Write(s.get()));
    int got = 0;
    ASSERT_TRUE(TakeUntil<dptune_dds_Result>(
        pr, r, [&] { return got == 1; }, [&](const dptune_dds_Result& x, const SampleMeta&) {
          ++got;
          EXPECT_EQ(ToString(x.run_id), "run-1");
          EXPECT_EQ(ToString(x.worker_id), "w-7");
          EXPECT_EQ(ToString(x.detail), "step size underflow at t=12.5");
          EXPECT_EQ(x.task_id, 42u);
          EXPECT_EQ(x.spec_hash, 99u);
          EXPECT_EQ(x.attempt, 2u);
          EXPECT_EQ(x.status, dptune_dds_RESULT_STEP_UNDERFLOW);
          EXPECT_EQ(x.cost, 1.0 / 3.0);
          EXPECT_EQ(x.ise, 2.5);
          EXPECT_EQ(x.iae, 3.5);
          EXPECT_EQ(x.itae, 4.5);
          EXPECT_EQ(x.effort, 5.5);
          EXPECT_EQ(x.rhs_evaluations, 1ULL << 40);
          EXPECT_EQ(x.elapsed_us, 777u);
        }));
  }
  // WorkerStatus
  {
    auto tw = MUST(WorkerStatusTopic::Create(pw, Unique("rt_WorkerStatus")));
    auto tr = MUST(WorkerStatusTopic::Create(pr, Unique("rt_WorkerStatus")));
    auto w = MUST(Writer<dptune_dds_WorkerStatus>::Create(pub, tw, WorkerStatusWriterQos()));
    auto r = MUST(Reader<dptune_dds_WorkerStatus>::Create(sub, tr, WorkerStatusReaderQos()));
    ASSERT_OK(w.WaitForReaders(1, kPatience));
    Sample<dptune_dds_WorkerStatus> s;
    ASSERT_OK(CopyString(s->worker_id, "w-7", "worker_id"));
    ASSERT_OK(CopyString(s->host, "node-3.example", "host"));
    s->pid = 4321;
    s->slots = 4;
    s->busy = 3;
    s->tasks_done = 1000;
    s->state = dptune_dds_WORKER_BUSY;
    s->updated_unix_ms = 1700000000123;
    ASSERT_OK(w.Write(s.get()));
    int got = 0;
    ASSERT_TRUE(TakeUntil<dptune_dds_WorkerStatus>(
        pr, r, [&] { return got == 1; },
        [&](const dptune_dds_WorkerStatus& x, const SampleMeta& m) {
          ++got;
          EXPECT_EQ(ToString(x.worker_id), "w-7");
          EXPECT_EQ(ToString(x.host), "node-3.example");
          EXPECT_EQ(x.pid, 4321);
          EXPECT_EQ(x.slots, 4u);
          EXPECT_EQ(x.busy, 3u);
          EXPECT_EQ(x.tasks_done, 1000u);
          EXPECT_EQ(x.state, dptune_dds_WORKER_BUSY);
          EXPECT_EQ(x.updated_unix_ms, 1700000000123);
          EXPECT_EQ(m.instance_state, InstanceState::kAlive);
        }));
  }
  // RunSpec (5000 octets: more than one 1344 B fragment) and RunStatus
  {
    auto tw = MUST(RunSpecTopic::Create(pw, Unique("rt_RunSpec")));
    auto tr = MUST(RunSpecTopic::Create(pr, Unique("rt_RunSpec")));
    auto w = MUST(Writer<dptune_dds_RunSpec>::Create(pub, tw, RunSpecQos()));
    auto r = MUST(Reader<dptune_dds_RunSpec>::Create(sub, tr, RunSpecQos()));
    ASSERT_OK(w.WaitForReaders(1, kPatience));
    Sample<dptune_dds_RunSpec> s;
    ASSERT_OK(CopyString(s->run_id, "run-1", "run_id"));
    std::vector<uint8_t> config(5000);
    for (size_t i = 0; i < config.size(); ++i) config[i] = static_cast<uint8_t>(i * 7 + 1);
    ASSERT_OK(AssignSequence(s->config, std::span<const uint8_t>(config), dptune_dds_MAX_CONFIG,
                             "config"));
    s->spec_hash = 0xabcdef;
    s->created_unix_ms = 1700000000000;
    ASSERT_OK(w.Write(s.get()));
    int got = 0;
    ASSERT_TRUE(TakeUntil<dptune_dds_RunSpec>(
        pr, r, [&] { return got == 1; }, [&](const dptune_dds_RunSpec& x, const SampleMeta&) {
          ++got;
          EXPECT_EQ(ToString(x.run_id), "run-1");
          EXPECT_EQ(x.spec_hash, 0xabcdefu);
          EXPECT_EQ(x.created_unix_ms, 1700000000000);
          auto v = SequenceToVector(x.config, dptune_dds_MAX_CONFIG, "config");
          ASSERT_TRUE(v.ok());
          EXPECT_EQ(*v, config);
        }));
  }
  {
    auto tw = MUST(RunStatusTopic::Create(pw, Unique("rt_RunStatus")));
    auto tr = MUST(RunStatusTopic::Create(pr, Unique("rt_RunStatus")));
    auto w = MUST(Writer<dptune_dds_RunStatus>::Create(pub, tw, RunStatusQos()));
    auto r = MUST(Reader<dptune_dds_RunStatus>::Create(sub, tr, RunStatusQos()));
    ASSERT_OK(w.WaitForReaders(1, kPatience));
    Sample<dptune_dds_RunStatus> s;
    ASSERT_OK(CopyString(s->run_id, "run-1", "run_id"));
    ASSERT_OK(CopyString(s->stop_reason, "max_iterations", "stop_reason"));
    const std::vector<double> best = {1.5, 2.5, 3.5};
    const std::vector<std::string> names = {"kq_x", "kq_y", "kq_psi_longest"};
    ASSERT_OK(AssignSequence(s->best_gains, best, dptune_dds_MAX_GAINS, "best_gains"));
    ASSERT_OK(AssignStrings(s->gain_names, names, dptune_dds_MAX_GAINS, "gain_names"));
    s->spec_hash = 5;
    s->iteration = 10;
    s->max_iterations = 50;
    s->evaluations = 300;
    s->cache_hits = 12;
    s->best_cost = 0.125;
    s->state = dptune_dds_RUN_RUNNING;
    s->workers_alive = 3;
    s->elapsed_s = 12.75;
    s->updated_unix_ms = 1700000000999;
    ASSERT_OK(w.Write(s.get()));
    int got = 0;
    ASSERT_TRUE(TakeUntil<dptune_dds_RunStatus>(
        pr, r, [&] { return got == 1; }, [&](const dptune_dds_RunStatus& x, const SampleMeta&) {
          ++got;
          EXPECT_EQ(ToString(x.run_id), "run-1");
          EXPECT_EQ(ToString(x.stop_reason), "max_iterations");
          EXPECT_EQ(*SequenceToVector(x.best_gains, dptune_dds_MAX_GAINS, "best_gains"), best);
          EXPECT_EQ(*StringsToVector(x.gain_names, dptune_dds_MAX_GAINS, "gain_names"), names);
          EXPECT_EQ(x.spec_hash, 5u);
          EXPECT_EQ(x.iteration, 10u);
          EXPECT_EQ(x.max_iterations, 50u);
          EXPECT_EQ(x.evaluations, 300u);
          EXPECT_EQ(x.cache_hits, 12u);
          EXPECT_EQ(x.best_cost, 0.125);
          EXPECT_EQ(x.state, dptune_dds_RUN_RUNNING);
          EXPECT_EQ(x.workers_alive, 3u);
          EXPECT_EQ(x.elapsed_s, 12.75);
          EXPECT_EQ(x.updated_unix_ms, 1700000000999);
        }));
  }
}

TEST(DdsAdapterTest, DisposeArrivesAsKeyOnlyInstanceEvent) {
  Participant p = MakeParticipant(BaseDomain());
  auto topic = MUST(TaskTopic::Create(p, Unique("dispose_Task")));
  auto pub = MUST(p.CreatePublisher());
  auto sub = MUST(p.CreateSubscriber());
  auto w = MUST(Writer<dptune_dds_Task>::Create(pub, topic, TaskWriterQos()));
  auto r = MUST(Reader<dptune_dds_Task>::Create(sub, topic, TaskReaderQos()));
  ASSERT_OK(w.WaitForReaders(1, kPatience));
  Sample<dptune_dds_Task> t;
  ASSERT_OK(CopyString(t->run_id, "run-d", "run_id"));
  t->task_id = 5;
  ASSERT_OK(w.Write(t.get()));
  int data = 0;
  ASSERT_TRUE(TakeUntil<dptune_dds_Task>(p, r, [&] { return data == 1; },
                                         [&](const dptune_dds_Task&, const SampleMeta&) { ++data; }));
  ASSERT_OK(w.Dispose(t.get()));
  int disposed = 0;
  ASSERT_TRUE(TakeUntil<dptune_dds_Task>(
      p, r, [&] { return disposed == 1; },
      [&](const dptune_dds_Task&, const SampleMeta&) { ADD_FAILURE() << "no data expected"; },
      [&](const dptune_dds_Task& key, const SampleMeta& meta) {
        ++disposed;
        EXPECT_EQ(meta.instance_state, InstanceState::kDisposed);
        EXPECT_EQ(ToString(key.run_id), "run-d");  // key fields are filled in key-only samples
        EXPECT_EQ(key.task_id, 5u);
      }));
}

TEST(DdsAdapterTest, PartitionsIsolate) {
  Participant p = MakeParticipant(BaseDomain());
  const std::string a = WorkerPartition(Unique("a"));
  const std::string b = WorkerPartition(Unique("b"));
  auto topic = MUST(TaskTopic::Create(p, Unique("part_Task")));
  auto pub_a = MUST(p.CreatePublisher({a}));
  auto pub_b = MUST(p.CreatePublisher({b}));
  auto wa = MUST(Writer<dptune_dds_Task>::Create(pub_a, topic, TaskWriterQos()));
  auto wb = MUST(Writer<dptune_dds_Task>::Create(pub_b, topic, TaskWriterQos()));
  auto sub_a = MUST(p.CreateSubscriber({a}));
  auto r = MUST(Reader<dptune_dds_Task>::Create(sub_a, topic, TaskReaderQos()));
  ASSERT_OK(wa.WaitForReaders(1, kPatience));
  EXPECT_EQ(*wb.MatchedReaders(), 0u);
  Sample<dptune_dds_Task> t;
  ASSERT_OK(CopyString(t->run_id, "from-b", "run_id"));
  ASSERT_OK(wb.Write(t.get()));
  ASSERT_OK(CopyString(t->run_id, "from-a", "run_id"));
  ASSERT_OK(wa.Write(t.get()));
  std::vector<std::string> seen;
  auto collect = [&](const dptune_dds_Task& s, const SampleMeta&) { seen.push_back(ToString(s.run_id)); };
  ASSERT_TRUE(TakeUntil<dptune_dds_Task>(p, r, [&] { return !seen.empty(); }, collect));
  std::this_thread::sleep_for(300ms);  // give a leaked sample the chance to show up
  ASSERT_TRUE(r.Take(collect, [](const dptune_dds_Task&, const SampleMeta&) {}).ok());
  EXPECT_EQ(seen, std::vector<std::string>{"from-a"});
  EXPECT_EQ(*wb.MatchedReaders(), 0u);
}

// The session handshake's transport: a Task writer's USER_DATA (WithUserData) is what the
// reader finds on the matched writer (MatchedWriterUserData); the WaitSet wakes on the match.
TEST(DdsAdapterTest, ReaderSeesTheUserDataOfItsMatchedWriters) {
  Participant p = MakeParticipant(BaseDomain());
  const std::string part = WorkerPartition(Unique("ud"));
  auto topic = MUST(TaskTopic::Create(p, Unique("ud_Task")));
  auto sub = MUST(p.CreateSubscriber({part}));
  auto r = MUST(Reader<dptune_dds_Task>::Create(sub, topic, TaskReaderQos()));
  auto ws = MUST(WaitSet::Create(p));
  ASSERT_OK(ws.AttachMatched(r, 7));
  EXPECT_TRUE(MUST(r.MatchedWriterUserData()).empty());
  const MatchCount before = MUST(r.MatchedWriterCount());
  EXPECT_EQ(before.current, 0u);

  auto pub = MUST(p.CreatePublisher({part}));
  Qos with = TaskWriterQos();
  ASSERT_OK(WithUserData(with, SessionUserData(0x00c0ffee12345678ull)));
  auto w1 = MUST(Writer<dptune_dds_Task>::Create(pub, topic, with));
  auto w2 = MUST(Writer<dptune_dds_Task>::Create(pub, topic, TaskWriterQos()));  // no user data
  const auto fired = MUST(ws.Wait(kPatience));
  EXPECT_EQ(fired, std::vector<intptr_t>{7});
  ASSERT_OK(r.WaitForWriters(2, kPatience));
  const MatchCount after = MUST(r.MatchedWriterCount());
  EXPECT_EQ(after.current, 2u);
  EXPECT_NE(after, before);
  auto data = MUST(r.MatchedWriterUserData());
  std::sort(data.begin(), data.end());
  EXPECT_EQ(data, (std::vector<std::string>{"", "00c0ffee12345678"}));
  EXPECT_TRUE(MUST(ws.Wait(50ms)).empty()) << "reading the count re-arms the condition";
  // The other way round: a writer sees the user data of the readers it matched.
  Qos reader_qos = TaskReaderQos();
  ASSERT_OK(WithUserData(reader_qos, "reader-2"));
  auto r2 = MUST(Reader<dptune_dds_Task>::Create(sub, topic, reader_qos));
  ASSERT_OK(w2.WaitForReaders(2, kPatience));
  auto readers = MUST(w2.MatchedReaderUserData());
  std::sort(readers.begin(), readers.end());
  EXPECT_EQ(readers, (std::vector<std::string>{"", "reader-2"}));

  ASSERT_OK(w1.Close());
  ASSERT_TRUE(TakeUntil<dptune_dds_Task>(
      p, r, [&] { return MUST(r.MatchedWriterUserData()) == std::vector<std::string>{""}; },
      [](const dptune_dds_Task&, const SampleMeta&) {}));
}

TEST(DdsAdapterTest, SessionUserDataRoundTripsAndRejectsOtherBytes) {
  EXPECT_EQ(SessionUserData(0xfeedbeefull), "00000000feedbeef");
  EXPECT_EQ(SessionUserData(~0ull), "ffffffffffffffff");
  EXPECT_EQ(MUST(ParseSessionUserData("00000000feedbeef")), 0xfeedbeefull);
  EXPECT_EQ(MUST(ParseSessionUserData(SessionUserData(0x8000000000000001ull))),
            0x8000000000000001ull);
  for (const char* bad : {"", "feedbeef", "00000000FEEDBEEF", "00000000feedbeeg",
                          "0000000000000000", "00000000feedbeef0"}) {
    const auto parsed = ParseSessionUserData(bad);
    EXPECT_FALSE(parsed.ok()) << bad;
    if (!parsed.ok()) {
      EXPECT_NE(parsed.status().message().find("user data"), std::string::npos);
    }
  }
  Qos q = TaskWriterQos();
  EXPECT_TRUE(WithUserData(q, std::string(kMaxUserData, 'x')).ok());
  const Status too_long = WithUserData(q, std::string(kMaxUserData + 1, 'x'));
  EXPECT_EQ(too_long.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(too_long.message().find("257 bytes"), std::string::npos) << too_long.message();
}

TEST(DdsAdapterTest, InvalidPartitionNamesAreRejected) {
  Participant p = MakeParticipant(BaseDomain());
  auto pub = p.CreatePublisher({"dptune.worker.*"});
  ASSERT_FALSE(pub.ok());
  EXPECT_EQ(pub.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(pub.status().message().find("wildcard"), std::string::npos);
  EXPECT_FALSE(p.CreateSubscriber({""}).ok());
}

TEST(DdsAdapterTest, LateJoinerGetsTransientLocalRunSpecAndLastRunStatus) {
  const uint32_t domain = BaseDomain();
  Participant pw = MakeParticipant(domain);
  auto spec_topic = MUST(RunSpecTopic::Create(pw, Unique("late_RunSpec")));
  auto status_topic = MUST(RunStatusTopic::Create(pw, Unique("late_RunStatus")));
  auto pub = MUST(pw.CreatePublisher({RunPartition("late")}));
  auto spec_w = MUST(Writer<dptune_dds_RunSpec>::Create(pub, spec_topic, RunSpecQos()));
  auto status_w = MUST(Writer<dptune_dds_RunStatus>::Create(pub, status_topic, RunStatusQos()));

  Sample<dptune_dds_RunSpec> spec;
  ASSERT_OK(CopyString(spec->run_id, "late-run", "run_id"));
  spec->spec_hash = 77;
  const std::vector<uint8_t> config = {1, 2, 3, 0, 255};
  ASSERT_OK(AssignSequence(spec->config, std::span<const uint8_t>(config), dptune_dds_MAX_CONFIG,
                           "config"));
  ASSERT_OK(spec_w.Write(spec.get()));
  Sample<dptune_dds_RunStatus> st;
  ASSERT_OK(CopyString(st->run_id, "late-run", "run_id"));
  for (uint32_t it = 1; it <= 3; ++it) {  // KEEP_LAST 1: only iteration 3 is kept
    st->iteration = it;
    ASSERT_OK(status_w.Write(st.get()));
  }

  // A separate participant that joins after the writes.
  Participant pr = MakeParticipant(domain);
  auto sub = MUST(pr.CreateSubscriber({RunPartition("late")}));
  auto spec_rt = MUST(RunSpecTopic::Create(pr, Unique("late_RunSpec")));
  auto status_rt = MUST(RunStatusTopic::Create(pr, Unique("late_RunStatus")));
  auto spec_r = MUST(Reader<dptune_dds_RunSpec>::Create(sub, spec_rt, RunSpecQos()));
  auto status_r = MUST(Reader<dptune_dds_RunStatus>::Create(sub, status_rt, RunStatusQos()));
  std::vector<uint8_t> got_config;
  bool got_spec = false;
  ASSERT_TRUE(TakeUntil<dptune_dds_RunSpec>(
      pr, spec_r, [&] { return got_spec; }, [&](const dptune_dds_RunSpec& x, const SampleMeta&) {
        got_spec = true;
        EXPECT_EQ(ToString(x.run_id), "late-run");
        EXPECT_EQ(x.spec_hash, 77u);
        got_config = *SequenceToVector(x.config, dptune_dds_MAX_CONFIG, "config");
      }));
  EXPECT_EQ(got_config, config);

  std::vector<uint32_t> iterations;
  const auto deadline = std::chrono::steady_clock::now() + kPatience;
  while (iterations.empty() && std::chrono::steady_clock::now() < deadline) {
    // Read (not take): a `dptune best` query leaves the sample in place.
    ASSERT_TRUE(status_r
                    .Read([&](const dptune_dds_RunStatus& x,
                              const SampleMeta&) { iterations.push_back(x.iteration); },
                          [](const dptune_dds_RunStatus&, const SampleMeta&) {})
                    .ok());
    if (iterations.empty()) std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(iterations, std::vector<uint32_t>{3});
}

TEST(DdsAdapterTest, KilledWorkerProcessBecomesNotAlive) {
  const uint32_t domain = BaseDomain();
  Participant p = MakeParticipant(domain);
  const std::string topic_name = Unique("live_WorkerStatus");
  auto topic = MUST(WorkerStatusTopic::Create(p, topic_name));
  auto sub = MUST(p.CreateSubscriber());
  auto r = MUST(Reader<dptune_dds_WorkerStatus>::Create(sub, topic, WorkerStatusReaderQos()));

  const pid_t child = SpawnSelf({"DPTUNE_DDS_TEST_CHILD=child-worker",
                                 "DPTUNE_DDS_TEST_DOMAIN=" + std::to_string(domain),
                                 "DPTUNE_DDS_TEST_TAG=" + Tag(), "DPTUNE_DDS_TEST_TOPIC=" + topic_name});
  ASSERT_GT(child, 0);

  int alive = 0;
  int32_t child_pid = 0;
  const bool joined = TakeUntil<dptune_dds_WorkerStatus>(
      p, r, [&] { return alive > 0; }, [&](const dptune_dds_WorkerStatus& x, const SampleMeta&) {
        ++alive;
        EXPECT_EQ(ToString(x.worker_id), "child-worker");
        child_pid = x.pid;
      });
  if (!joined) {
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    FAIL() << "no WorkerStatus from the child within the bound";
  }
  EXPECT_EQ(child_pid, child);

  ASSERT_EQ(kill(child, SIGKILL), 0);
  const auto killed_at = std::chrono::steady_clock::now();
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status));

  InstanceState state = InstanceState::kAlive;
  std::string lost;
  ASSERT_TRUE(TakeUntil<dptune_dds_WorkerStatus>(
      p, r, [&] { return state != InstanceState::kAlive; },
      [](const dptune_dds_WorkerStatus&, const SampleMeta&) {},
      [&](const dptune_dds_WorkerStatus& key, const SampleMeta& meta) {
        state = meta.instance_state;
        lost = ToString(key.worker_id);
      }))
      << "the killed worker stayed alive for more than " << kPatience.count() << " s";
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  // Informational only (no timed assertion): DDS-NOTES.md measured 0.23-0.91 s for a 1 s lease.
  std::printf("[ info ] liveliness loss seen %.3f s after SIGKILL (%s)\n", seconds,
              state == InstanceState::kDisposed ? "NOT_ALIVE_DISPOSED" : "NOT_ALIVE_NO_WRITERS");
  EXPECT_EQ(lost, "child-worker");
}

// `run -w N`'s discovery (LocalWorkerConfigXml / LocalCoordinatorConfigXml): a coordinator finds
// workers that announce themselves to nobody, and those workers never find each other, so their
// discovery and liveliness traffic grows with N, not N². The control: workers that announce
// (LoopbackConfigXml) do find each other, so the probe would see it. Real processes: Cyclone has
// one discovery instance per process and domain.
TEST(DdsAdapterTest, WorkersThatDoNotAnnounceAreFoundButNeverFindEachOther) {
  for (const bool announce : {false, true}) {
    SCOPED_TRACE(announce ? "workers announce (control)" : "workers do not announce");
    const uint32_t domain = (BaseDomain() + (announce ? 6 : 5)) % 230;
    ParticipantOptions o;
    o.domain_id = domain;
    o.config = announce ? LoopbackConfigXml(Tag()) : LocalCoordinatorConfigXml(Tag());
    Participant p = MUST(Participant::Create(o));
    const std::string topic_name = Unique(announce ? "loud_WorkerStatus" : "quiet_WorkerStatus");
    auto topic = MUST(WorkerStatusTopic::Create(p, topic_name));
    auto sub = MUST(p.CreateSubscriber());
    auto r = MUST(Reader<dptune_dds_WorkerStatus>::Create(sub, topic, WorkerStatusReaderQos()));

    std::vector<pid_t> children;
    for (const char* name : {"sibling-a", "sibling-b"}) {
      const pid_t child = SpawnSelf({std::string("DPTUNE_DDS_TEST_SIBLING=") + name,
                                     std::string("DPTUNE_DDS_TEST_ANNOUNCE=") + (announce ? "1" : "0"),
                                     "DPTUNE_DDS_TEST_DOMAIN=" + std::to_string(domain),
                                     "DPTUNE_DDS_TEST_TAG=" + Tag(),
                                     "DPTUNE_DDS_TEST_TOPIC=" + topic_name});
      ASSERT_GT(child, 0);
      children.push_back(child);
    }
    std::map<std::string, std::string> saw;  // worker id -> its latest "saw <n>"
    auto take = [&](const dptune_dds_WorkerStatus& x, const SampleMeta&) {
      saw[ToString(x.worker_id)] = ToString(x.host);
    };
    const bool both = TakeUntil<dptune_dds_WorkerStatus>(p, r, [&] { return saw.size() == 2; }, take);
    // Time for the siblings to find each other if they can (announcing participants on loopback
    // match in well under a second; DDS-NOTES.md), then their latest word.
    const auto settle = std::chrono::steady_clock::now() + 2500ms;
    TakeUntil<dptune_dds_WorkerStatus>(
        p, r, [&] { return std::chrono::steady_clock::now() > settle; }, take);
    // A killed worker is still seen to go (its liveliness reaches the participant that found it).
    bool lost = false;
    if (both) {
      kill(children[0], SIGKILL);
      TakeUntil<dptune_dds_WorkerStatus>(
          p, r, [&] { return lost; }, take,
          [&](const dptune_dds_WorkerStatus& key, const SampleMeta& meta) {
            lost = lost || (ToString(key.worker_id) == "sibling-a" &&
                            meta.instance_state != InstanceState::kAlive);
          });
    }
    for (pid_t child : children) {
      kill(child, SIGKILL);
      waitpid(child, nullptr, 0);
    }
    ASSERT_TRUE(both) << "the test's participant did not find both workers";
    EXPECT_TRUE(lost) << "the killed worker stayed alive for more than " << kPatience.count() << " s";
    const std::string expected = announce ? "saw 1" : "saw 0";
    EXPECT_EQ(saw["sibling-a"], expected);
    EXPECT_EQ(saw["sibling-b"], expected);
  }
}

TEST(DdsAdapterTest, OversizeStringsAndSequencesAreStatuses) {
  Sample<dptune_dds_Task> t;
  ASSERT_OK(CopyString(t->run_id, std::string(63, 'r'), "Task.run_id"));
  const Status too_long = CopyString(t->run_id, std::string(64, 'x'), "Task.run_id");
  EXPECT_EQ(too_long.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(too_long.message(), "Task.run_id: 64 characters exceed the bound of 63");
  EXPECT_EQ(ToString(t->run_id), std::string(63, 'r'));  // unchanged by the failed copy
  EXPECT_FALSE(CopyString(t->worker_id, std::string("a\0b", 3), "worker_id").ok());

  const std::vector<double> seventeen(17, 1.0);
  const Status seq = AssignSequence(t->gains, seventeen, dptune_dds_MAX_GAINS, "Task.gains");
  EXPECT_EQ(seq.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(seq.message(), "Task.gains: 17 elements exceed the bound of 16");
  EXPECT_EQ(t->gains._length, 0u);

  Sample<dptune_dds_RunStatus> rs;
  const Status name = AssignStrings(rs->gain_names, {"ok", std::string(16, 'n')},
                                    dptune_dds_MAX_GAINS, "gain_names");
  EXPECT_EQ(name.message(), "gain_names[1]: 16 characters exceed the bound of 15");
  EXPECT_FALSE(AssignStrings(rs->gain_names, std::vector<std::string>(17, "g"),
                             dptune_dds_MAX_GAINS, "gain_names")
                   .ok());

  std::vector<uint8_t> big(dptune_dds_MAX_CONFIG + 1);
  Sample<dptune_dds_RunSpec> spec;
  EXPECT_FALSE(AssignSequence(spec->config, std::span<const uint8_t>(big), dptune_dds_MAX_CONFIG,
                              "config")
                   .ok());

  // A hand-built over-long sequence bypassing the helpers: Cyclone refuses it, the adapter says so.
  Participant p = MakeParticipant(BaseDomain());
  auto topic = MUST(TaskTopic::Create(p, Unique("oversize_Task")));
  auto pub = MUST(p.CreatePublisher());
  auto w = MUST(Writer<dptune_dds_Task>::Create(pub, topic, TaskWriterQos()));
  dptune_dds_Task raw{};
  std::vector<double> buffer(17, 2.0);
  raw.gains._buffer = buffer.data();
  raw.gains._length = raw.gains._maximum = 17;
  raw.gains._release = false;
  const Status write = w.Write(raw);
  EXPECT_FALSE(write.ok());
  EXPECT_EQ(write.code(), StatusCode::kInvalidArgument) << write.message();
  EXPECT_NE(write.message().find("dds_write"), std::string::npos) << write.message();

  // Received sequences are checked too.
  dptune_dds_Gains fake{};
  fake._length = 17;
  fake._buffer = buffer.data();
  EXPECT_FALSE(SequenceToVector(fake, dptune_dds_MAX_GAINS, "gains").ok());
}

TEST(DdsAdapterTest, ConfigBuilderProducesAcceptedXml) {
  CycloneConfigOptions o;
  o.tag = Tag() + "-<&>";  // escaped
  o.peers = {"${DPTUNE_TEST_UNSET_PEER:-127.0.0.1}"};
  o.lease_duration = 3s;
  o.spdp_interval = 1s;
  o.writer_linger = 0ms;
  auto xml = BuildConfigXml(o);
  ASSERT_TRUE(xml.ok()) << xml.status().message();
  EXPECT_NE(xml->find("<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>"), std::string::npos);
  EXPECT_NE(xml->find("<WriterLingerDuration>0ms</WriterLingerDuration>"), std::string::npos);
  ParticipantOptions po;
  po.domain_id = (BaseDomain() + 1) % 230;
  po.config = *xml;
  auto p = Participant::Create(po);
  ASSERT_TRUE(p.ok()) << p.status().message();

  // Same domain, other config in the same process: refused with a reason.
  po.config = LoopbackConfigXml("other");
  auto clash = Participant::Create(po);
  ASSERT_FALSE(clash.ok());
  EXPECT_NE(clash.status().message().find("different config"), std::string::npos);

  CycloneConfigOptions bad;
  bad.max_auto_participant_index = 500;
  EXPECT_EQ(BuildConfigXml(bad).status().code(), StatusCode::kInvalidArgument);

  // A participant that does not announce itself sends its announcements nowhere, and has no
  // peers of its own to list.
  CycloneConfigOptions quiet;
  quiet.announce = false;
  auto quiet_xml = BuildConfigXml(quiet);
  ASSERT_TRUE(quiet_xml.ok()) << quiet_xml.status().message();
  EXPECT_NE(quiet_xml->find(std::string("<Peers><Peer Address=\"") + kNowherePeer + "\"/></Peers>"),
            std::string::npos)
      << *quiet_xml;
  quiet.peers = {"10.0.0.1"};
  EXPECT_EQ(BuildConfigXml(quiet).status().code(), StatusCode::kInvalidArgument);

  ParticipantOptions bogus;
  bogus.domain_id = (BaseDomain() + 2) % 230;
  bogus.config = "<Discovery><NoSuchElement>1</NoSuchElement></Discovery>";
  auto rejected = Participant::Create(bogus);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.status().message().find("dds_create_domain"), std::string::npos);

  ParticipantOptions out_of_range;
  out_of_range.domain_id = 233;
  EXPECT_EQ(Participant::Create(out_of_range).status().code(), StatusCode::kInvalidArgument);
}

TEST(DdsAdapterTest, ShippedDockerConfigsParse) {
  const std::string dir = std::string(DPTUNE_SOURCE_DIR) + "/docker/cyclonedds/";
  uint32_t offset = 3;
  for (const char* file : {"loopback.xml", "multicast.xml", "unicast-peers.xml"}) {
    ParticipantOptions o;
    o.domain_id = (BaseDomain() + offset++) % 230;
    o.config = "file://" + dir + file;
    auto p = Participant::Create(o);
    EXPECT_TRUE(p.ok()) << file << ": " << p.status().message();
  }
}

TEST(DdsAdapterTest, WaitSetTimesOutAndWakesOnGuard) {
  Participant p = MakeParticipant(BaseDomain());
  auto ws = MUST(WaitSet::Create(p));
  auto guard = MUST(GuardCondition::Create(p));
  ASSERT_OK(ws.AttachGuard(guard, 7));
  auto none = ws.Wait(20ms);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    EXPECT_TRUE(guard.Trigger().ok());
  });
  auto fired = ws.Wait(kPatience);
  t.join();
  ASSERT_TRUE(fired.ok());
  EXPECT_EQ(*fired, std::vector<intptr_t>{7});
  ASSERT_OK(guard.Reset());
  ASSERT_OK(ws.Detach(guard.handle()));
}

}  // namespace
}  // namespace dptune::dds
