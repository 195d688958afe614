// The session handshake (docs/dds.md, "Handshake"): the coordinator sends a task to a worker
// only when its Task writer has matched a reader, the worker's WorkerStatus lists the
// coordinator's session in ready_sessions (the worker's Task reader has matched the writer, whose
// QoS user_data carries the session, and the worker's Result writer has matched the coordinator's
// Result reader, whose user_data carries it too), and
// the coordinator's Result reader has matched the worker's Result writer (the worker's name in
// its user_data). A real `dptune coordinator` and `dptune worker` on loopback with two in-test
// workers: one that announces itself but never confirms the session (its Task reader does match
// the writer: under the old "publication_matched > 0" rule it was usable), and one that confirms
// it the way `dptune worker` does and answers its tasks.

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/messages/limits.hpp"
#include "common/dds/messages/result.hpp"
#include "common/dds/messages/run_spec.hpp"
#include "common/dds/messages/task.hpp"
#include "common/dds/messages/worker_status.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/waitset.hpp"
#include "tests/dds/process_harness.hpp"
#include "tests/support/must.hpp"

namespace dptune::testing {
namespace {

using ::dptune::testing::Must;

/// A worker in this process, on its own participant: WorkerStatus (1 thread, 2 slots), a Task
/// reader in its partition, the RunSpec reader (for the session), a Result writer (its name as
/// user data). With confirm, it lists the session once its Task reader has matched a writer
/// carrying it and its Result writer a reader carrying it, and answers every task with synthetic
/// OK results (cost = sum of (g - 1)^2); without, it lists nothing and answers nothing.
class InTestWorker {
 public:
  InTestWorker(const std::string& tag, std::string name, std::string run_id, bool confirm)
      : name_(std::move(name)), run_id_(std::move(run_id)), confirm_(confirm) {
    dds::ParticipantOptions o;
    o.config = dds::LoopbackConfigXml(tag);
    participant_.emplace(Must(dds::Participant::Create(o)));
    task_topic_.emplace(Must(messages::CreateTopic<messages::TaskMessage>(*participant_)));
    result_topic_.emplace(Must(messages::CreateTopic<messages::ResultMessage>(*participant_)));
    status_topic_.emplace(Must(messages::CreateTopic<messages::WorkerStatusMessage>(*participant_)));
    spec_topic_.emplace(Must(messages::CreateTopic<messages::RunSpecMessage>(*participant_)));
    task_sub_.emplace(Must(participant_->CreateSubscriber({dds::WorkerPartition(name_)})));
    default_sub_.emplace(Must(participant_->CreateSubscriber()));
    default_pub_.emplace(Must(participant_->CreatePublisher()));
    result_pub_.emplace(Must(participant_->CreatePublisher({dds::RunPartition(run_id_)})));
    tasks_.emplace(Must(messages::TaskReader::Create(*task_sub_, *task_topic_, dds::TaskReaderQos())));
    specs_.emplace(Must(messages::RunSpecReader::Create(*default_sub_, *spec_topic_, dds::RunSpecQos())));
    status_.emplace(Must(messages::WorkerStatusWriter::Create(*default_pub_, *status_topic_,
                                                             dds::WorkerStatusWriterQos())));
    dds::Qos result_qos = dds::ResultWriterQos();
    EXPECT_TRUE(dds::WithUserData(result_qos, name_).ok());
    results_.emplace(Must(messages::ResultWriter::Create(*result_pub_, *result_topic_, result_qos)));
    waitset_.emplace(Must(dds::WaitSet::Create(*participant_)));
    EXPECT_TRUE(waitset_->AttachReader(*tasks_, 1).ok());
    EXPECT_TRUE(waitset_->AttachReader(*specs_, 2).ok());
    EXPECT_TRUE(waitset_->AttachMatched(*tasks_, 3).ok());
    thread_ = std::thread([this] { Loop(); });
  }
  ~InTestWorker() { Stop(); }

  /// Disposes the status (the coordinator forgets the worker) and stops the thread.
  void Stop() {
    if (!thread_.joinable()) return;
    stop_ = true;
    thread_.join();
    (void)status_->Dispose({name_});
  }
  int64_t tasks() const { return tasks_seen_; }
  /// Its Task reader matched a writer with the run's session in its user data.
  bool saw_session_writer() const { return saw_session_writer_; }

 private:
  void WriteStatus(bool list_session) {
    messages::WorkerStatusMessage s;
    s.worker_id = name_;
    s.protocol = messages::kProtocol;
    s.host = "in-test";
    s.threads = 1;
    s.slots = 2;
    if (list_session) s.ready_sessions = {session_};
    EXPECT_TRUE(status_->Write(s).ok());
  }

  void Answer(const messages::TaskMessage& t) {
    messages::ResultMessage r;
    r.run_id = t.run_id;
    r.worker_id = t.worker_id;
    r.task_id = t.task_id;
    r.spec_hash = t.spec_hash;
    r.session = t.session;
    for (size_t i = 0; i < t.jobs.size(); ++i) {
      messages::ResultMessage::Entry e;
      e.job_id = t.jobs[i].job_id;
      e.attempt = t.jobs[i].attempt;
      const auto gains = t.GainsOf(i);
      for (double g : gains) e.cost += (g - 1.0) * (g - 1.0);
      e.ise = e.cost;
      e.gains_hash = messages::GainsHash(gains.data(), gains.size());
      r.results.push_back(e);
    }
    EXPECT_TRUE(results_->Write(r).ok());
  }

  void Loop() {
    bool listed = false;
    auto last_status = Clock::now() - 1s;
    while (!stop_) {
      (void)waitset_->Wait(20ms);
      (void)specs_->Take(
          [&](Expected<messages::RunSpecMessage> s, const dds::SampleMeta& meta) {
            if (s.ok() && meta.instance_state == dds::InstanceState::kAlive &&
                s->run_id == run_id_) {
              session_ = s->session;
            }
          },
          [](const messages::RunSpecMessage::Key&, const dds::SampleMeta&) {});
      (void)tasks_->Take(
          [&](Expected<messages::TaskMessage> t, const dds::SampleMeta&) {
            ASSERT_TRUE(t.ok()) << t.status().message();
            ++tasks_seen_;
            if (confirm_) Answer(*t);
          },
          [](const messages::TaskMessage::Key&, const dds::SampleMeta&) {});
      (void)tasks_->MatchedWriterCount();  // re-arms the match condition
      bool matched = false;
      if (session_ != 0) {
        auto data = tasks_->MatchedWriterUserData();
        EXPECT_TRUE(data.ok()) << data.status().message();
        if (data.ok()) {
          for (const std::string& d : *data) matched |= d == dds::SessionUserData(session_);
        }
      }
      if (matched) saw_session_writer_ = true;
      bool result_path = false;  // the Result writer matched the coordinator's Result reader
      if (session_ != 0) {
        auto readers = results_->MatchedReaderUserData();
        EXPECT_TRUE(readers.ok()) << readers.status().message();
        if (readers.ok()) {
          for (const std::string& d : *readers) result_path |= d == dds::SessionUserData(session_);
        }
      }
      const bool list = confirm_ && matched && result_path;
      if (list != listed || Clock::now() - last_status >= 200ms) {
        WriteStatus(list);
        listed = list;
        last_status = Clock::now();
      }
    }
  }

  std::string name_, run_id_;
  bool confirm_;
  uint64_t session_ = 0;
  std::optional<dds::Participant> participant_;
  std::optional<messages::TopicOf<messages::TaskMessage>> task_topic_;
  std::optional<messages::TopicOf<messages::ResultMessage>> result_topic_;
  std::optional<messages::TopicOf<messages::WorkerStatusMessage>> status_topic_;
  std::optional<messages::TopicOf<messages::RunSpecMessage>> spec_topic_;
  std::optional<dds::Subscriber> task_sub_, default_sub_;
  std::optional<dds::Publisher> default_pub_, result_pub_;
  std::optional<messages::TaskReader> tasks_;
  std::optional<messages::RunSpecReader> specs_;
  std::optional<messages::WorkerStatusWriter> status_;
  std::optional<messages::ResultWriter> results_;
  std::optional<dds::WaitSet> waitset_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> tasks_seen_{0};

  std::atomic<bool> saw_session_writer_{false};
};

using HandshakeTest = DdsProcessTest;

TEST_F(HandshakeTest, NoTaskGoesToAWorkerThatHasNotConfirmedTheSession) {
  // 40 iterations x 30 particles without cache or pruning. (The coordinator warns about a worker
  // that stays unconfirmed for 5 s; the run may be shorter, so that line is not asserted.)
  const std::string config = ConfigWith(R"(optimizer {
  variant: GBEST
  swarm_size: 30
  inertia: 0.729
  c1: 1.494
  c2: 1.494
  max_iterations: 40
  function_tolerance: 1e-6
  max_stall_iterations: 100000
  seed: 1
  cache: false
  prune: false
  initial_velocity: UNIFORM
})", "short");
  const std::string run_id = "handshake-" + std::to_string(::getpid());
  const std::string out = Path("dds");
  // Both in-test workers are there before the coordinator: it sees them at once.
  InTestWorker silent(tag_, "silent", run_id, /*confirm=*/false);
  InTestWorker confirming(tag_, "confirming", run_id, /*confirm=*/true);
  StartWorker("real");
  // Two ready workers to start with: "real" and "confirming" (never "silent").
  Process& coordinator = StartCoordinator({"--run-id", run_id, "-c", config, "-o", out,
                                         "--min-workers", "2"},
                                        "handshake");
  ASSERT_EQ(coordinator.Wait(kRunPatience), 0) << coordinator.Err();
  confirming.Stop();
  silent.Stop();

  EXPECT_TRUE(silent.saw_session_writer())
      << "the coordinator's Task writer matched the silent worker's reader: it would have been "
         "'ready' by publication_matched alone";
  EXPECT_EQ(silent.tasks(), 0) << "a task went to a worker that never confirmed the session";
  EXPECT_TRUE(confirming.saw_session_writer());
  EXPECT_GT(confirming.tasks(), 0);
  EXPECT_EQ(WorkersInEvaluations(out), (std::set<std::string>{"real", "confirming"}));
  const auto stats = ReadJson(out + "/dds_stats.json");
  ASSERT_FALSE(stats.is_discarded());
  EXPECT_EQ(stats["workers_seen"], 3) << StatsLine(stats);
  EXPECT_EQ(stats["reissued"], 0) << StatsLine(stats);
  EXPECT_EQ(stats["dropped_total"], 0) << StatsLine(stats);
  EXPECT_EQ(stats["results_accepted"], ReadJson(out + "/best.json")["evaluations"])
      << StatsLine(stats);
}

}  // namespace
}  // namespace dptune::testing
