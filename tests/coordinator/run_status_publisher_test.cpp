// RunStatusPublisher through a real Cyclone participant on loopback: at most one RUNNING sample
// per 100 ms, and an iteration held back by that limit still reaches readers once it has passed
// (no further iteration needed), so `dptune best` never lags a slow-then-quiet run.

#include "config/config_proto.hpp"
#include "coordinator/run_status_publisher.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>

#include "common/dds/config.hpp"
#include "common/dds/messages/run_status.hpp"
#include "common/dds/qos.hpp"
#include "config/config.hpp"
#include "tests/support/must.hpp"

namespace dptune {
namespace {

using namespace std::chrono_literals;

// Discovery and delivery on loopback take milliseconds; this is only the give-up bound.
constexpr auto kPatience = 10s;

using testing::Must;

RunSetup TwoGainSetup() {
  auto config = ParseConfigText(R"(
    scenario { t_final_s: 600 }
    search { name: "kq1" lower: 0.01 upper: 10 }
    search { name: "kq3" lower: 0.01 upper: 10 }
    optimizer { swarm_size: 4 max_iterations: 50 seed: 3 })",
                                "publisher.textproto");
  EXPECT_TRUE(config.ok()) << config.status().message();
  return Must(MakeRunSetup(*config, "publisher.textproto", std::nullopt));
}

IterationReport Iteration(int i) {
  IterationReport r;
  r.run_id = "pub";
  r.iteration = i;
  r.max_iterations = 50;
  r.evaluations = 4 * i;
  r.best_cost = 100.0 / i;
  r.best_position = {1.0, 2.0};
  return r;
}

class RunStatusPublisherTest : public ::testing::Test {
 protected:
  RunStatusPublisherTest() {
    dds::ParticipantOptions o;
    o.domain_id = static_cast<uint32_t>(::getpid()) % 200;
    o.config = dds::LoopbackConfigXml("dptune-publisher-test-" + std::to_string(::getpid()));
    participant_.emplace(Must(dds::Participant::Create(o)));
    topic_.emplace(Must(messages::CreateTopic<messages::RunStatusMessage>(*participant_)));
    subscriber_.emplace(Must(participant_->CreateSubscriber()));
    reader_.emplace(Must(messages::RunStatusReader::Create(*subscriber_, *topic_,
                                                          dds::RunStatusQos())));
  }

  /// Reads until a sample has iteration >= want, or kPatience passes; the newest iteration seen.
  uint32_t WaitForIteration(uint32_t want) {
    uint32_t newest = 0;
    const auto give_up = std::chrono::steady_clock::now() + kPatience;
    while (newest < want && std::chrono::steady_clock::now() < give_up) {
      auto taken = reader_->Take(
          [&](Expected<messages::RunStatusMessage> m, const dds::SampleMeta&) {
            ASSERT_TRUE(m.ok()) << m.status().message();
            newest = std::max(newest, m->iteration);
            ++samples_;
          },
          [](const messages::RunStatusMessage::Key&, const dds::SampleMeta&) {});
      EXPECT_TRUE(taken.ok());
      std::this_thread::sleep_for(5ms);
    }
    return newest;
  }

  /// Takes what the reader holds now.
  void TakeAll() {
    auto taken = reader_->Take(
        [&](Expected<messages::RunStatusMessage> m, const dds::SampleMeta&) {
          EXPECT_TRUE(m.ok());
          ++samples_;
        },
        [](const messages::RunStatusMessage::Key&, const dds::SampleMeta&) {});
    EXPECT_TRUE(taken.ok());
  }

  std::optional<dds::Participant> participant_;
  std::optional<messages::TopicOf<messages::RunStatusMessage>> topic_;
  std::optional<dds::Subscriber> subscriber_;
  std::optional<messages::RunStatusReader> reader_;
  int samples_ = 0;
};

TEST_F(RunStatusPublisherTest, AnIterationHeldByTheRateLimitIsWrittenWhenItsTimeComes) {
  const RunSetup setup = TwoGainSetup();
  auto publisher = Must(RunStatusPublisher::Create(*participant_, setup, "pub", "/tmp/pub",
                                                   [] { return 3; }));
  ASSERT_TRUE(reader_->WaitForWriters(1, kPatience).ok());
  publisher->OnIteration(Iteration(1));  // written at once
  publisher->OnIteration(Iteration(2));  // within 100 ms of the first: held
  publisher->OnIteration(Iteration(3));  // replaces it
  // No further iteration comes: the flusher must still deliver the newest one.
  EXPECT_EQ(WaitForIteration(3), 3u);
  // Three iterations inside 100 ms give at most two samples (the first, then the newest).
  std::this_thread::sleep_for(300ms);
  TakeAll();
  EXPECT_LE(samples_, 2);
  EXPECT_GE(samples_, 1);
}

TEST_F(RunStatusPublisherTest, FinishedReplacesAHeldRunningSample) {
  const RunSetup setup = TwoGainSetup();
  auto publisher = Must(RunStatusPublisher::Create(*participant_, setup, "pub", "/tmp/pub",
                                                   [] { return 1; }));
  ASSERT_TRUE(reader_->WaitForWriters(1, kPatience).ok());
  publisher->OnIteration(Iteration(1));
  publisher->OnIteration(Iteration(2));  // held
  TuningResult result;
  result.iterations = 2;
  result.evaluations = 8;
  result.best_cost = 50;
  result.best_position = {1.0, 2.0};
  ASSERT_TRUE(publisher->PublishFinished(result).ok());
  std::this_thread::sleep_for(300ms);  // past the interval: a late RUNNING write would show now
  std::optional<messages::RunStatusMessage> last;
  ASSERT_TRUE(reader_
                  ->Take([&](Expected<messages::RunStatusMessage> m,
                             const dds::SampleMeta&) { last = *m; },
                         [](const messages::RunStatusMessage::Key&, const dds::SampleMeta&) {})
                  .ok());
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->state, messages::RunState::kFinished);
  EXPECT_EQ(last->iteration, 2u);
  EXPECT_EQ(last->workers_alive, 1u);
}

}  // namespace
}  // namespace dptune
