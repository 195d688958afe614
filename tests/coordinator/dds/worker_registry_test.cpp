// The worker registry with a fake clock: the handshake (both paths and the session), leaving,
// loss, a restart under the same name within the lease, twins, another protocol, and the
// patience warning. Nothing sleeps.

#include <algorithm>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/dds/messages/limits.hpp"
#include "coordinator/dds/worker_registry.hpp"

namespace dptune::scheduling {
namespace {

using namespace std::chrono_literals;
using Kind = RegistryEvent::Kind;
using ::testing::HasSubstr;

constexpr uint64_t kSession = 77;
const TimePoint kT0{};

messages::WorkerStatusMessage Status(const std::string& id, bool lists = true) {
  messages::WorkerStatusMessage s;
  s.worker_id = id;
  s.protocol = messages::kProtocol;
  s.host = "host";
  s.pid = 1;
  s.threads = 2;
  s.slots = 128;
  if (lists) s.ready_sessions = {kSession};
  return s;
}

std::vector<Kind> Kinds(const std::vector<RegistryEvent>& events) {
  std::vector<Kind> k;
  for (const RegistryEvent& e : events) k.push_back(e.kind);
  return k;
}

bool Has(const std::vector<RegistryEvent>& events, Kind kind) {
  return std::any_of(events.begin(), events.end(),
                     [&](const RegistryEvent& e) { return e.kind == kind; });
}

WorkerRegistry Make() { return WorkerRegistry({kSession, "run"}); }

/// A worker through the whole handshake.
void Ready(WorkerRegistry& r, const std::string& id, uint64_t publication, TimePoint now) {
  (void)r.OnStatus(Status(id), publication, now);
  (void)r.OnTaskPathMatched(id, now);
  (void)r.OnResultWriters({id}, now);
}

TEST(WorkerRegistryTest, AWorkerIsReadyOnlyWhenBothPathsAndTheSessionAreConfirmed) {
  WorkerRegistry r = Make();
  auto joined = r.OnStatus(Status("w", /*lists=*/false), 1, kT0);
  EXPECT_EQ(Kinds(joined), (std::vector<Kind>{Kind::kJoined, Kind::kInfo}));
  EXPECT_EQ(r.ReadyCount(), 0);
  EXPECT_EQ(r.AwaitingTaskPath(), std::vector<std::string>{"w"});
  EXPECT_FALSE(Has(r.OnTaskPathMatched("w", kT0), Kind::kReady));
  EXPECT_FALSE(r.AwaitingResultPath());  // the session is not confirmed yet
  EXPECT_FALSE(Has(r.OnStatus(Status("w"), 1, kT0), Kind::kReady));
  EXPECT_TRUE(r.AwaitingResultPath());
  EXPECT_FALSE(Has(r.OnResultWriters({"someone-else"}, kT0), Kind::kReady));
  const auto ready = r.OnResultWriters({"w", "someone-else"}, kT0);
  ASSERT_EQ(Kinds(ready), std::vector<Kind>{Kind::kReady});
  EXPECT_EQ(ready[0].threads, 2u);
  EXPECT_EQ(ready[0].slots, 128u);
  EXPECT_EQ(r.ReadyCount(), 1);
  EXPECT_EQ(r.workers_seen(), 1);
}

TEST(WorkerRegistryTest, NoLongerListingTheSessionOrLeavingPausesIt) {
  WorkerRegistry r = Make();
  Ready(r, "w", 1, kT0);
  EXPECT_EQ(Kinds(r.OnStatus(Status("w", false), 1, kT0)), std::vector<Kind>{Kind::kPaused});
  EXPECT_EQ(Kinds(r.OnStatus(Status("w"), 1, kT0)), std::vector<Kind>{Kind::kReady});
  auto leaving = Status("w");
  leaving.state = messages::WorkerState::kLeaving;
  EXPECT_EQ(Kinds(r.OnStatus(leaving, 1, kT0)), (std::vector<Kind>{Kind::kInfo, Kind::kPaused}));
  EXPECT_EQ(r.ReadyCount(), 0);
  // Its instance disposed after it left: lost, marked as having left.
  const auto gone = r.OnGone("w", LossReason::kGone);
  ASSERT_EQ(Kinds(gone), std::vector<Kind>{Kind::kLost});
  EXPECT_TRUE(gone[0].was_leaving);
  EXPECT_EQ(r.KnownCount(), 0);
}

TEST(WorkerRegistryTest, NewCapacityOfAReadyWorkerIsReported) {
  WorkerRegistry r = Make();
  Ready(r, "w", 1, kT0);
  auto more = Status("w");
  more.threads = 8;
  const auto events = r.OnStatus(more, 1, kT0);
  ASSERT_EQ(Kinds(events), std::vector<Kind>{Kind::kCapacity});
  EXPECT_EQ(events[0].threads, 8u);
}

TEST(WorkerRegistryTest, AKilledWorkerIsLostAndMayRejoin) {
  WorkerRegistry r = Make();
  Ready(r, "w", 1, kT0);
  const auto lost = r.OnGone("w", LossReason::kGone);
  ASSERT_EQ(Kinds(lost), std::vector<Kind>{Kind::kLost});
  EXPECT_FALSE(lost[0].was_leaving);
  EXPECT_TRUE(r.OnGone("w", LossReason::kGone).empty());  // once
  EXPECT_TRUE(Has(r.OnStatus(Status("w"), 2, kT0 + 1s), Kind::kJoined));
  EXPECT_EQ(r.workers_seen(), 2);
}

TEST(WorkerRegistryTest, ARestartUnderTheSameNameWithinTheLeaseIsALossWhenTheOldWriterFallsSilent) {
  WorkerRegistry r = Make();
  Ready(r, "w", 1, kT0);
  // The new process (writer 2) writes every 0.5 s; the old one (writer 1) is dead.
  for (auto t = 500ms; t <= 1500ms; t += 500ms) {
    EXPECT_TRUE(r.Tick(kT0 + t).empty()) << t.count();
    (void)r.OnStatus(Status("w"), 2, kT0 + t);
  }
  const auto events = r.Tick(kT0 + 1600ms);
  ASSERT_EQ(Kinds(events), std::vector<Kind>{Kind::kLost});
  EXPECT_EQ(events[0].loss, LossReason::kRestarted);
  // Its next status makes it a new worker.
  EXPECT_TRUE(Has(r.OnStatus(Status("w"), 2, kT0 + 2s), Kind::kJoined));
}

TEST(WorkerRegistryTest, TwoLiveProcessesUnderOneNameAreWarnedOnce) {
  WorkerRegistry r = Make();
  Ready(r, "w", 1, kT0);
  std::vector<RegistryEvent> all;
  for (auto t = 100ms; t <= 3s; t += 100ms) {
    (void)r.OnStatus(Status("w"), t.count() % 200 == 0 ? 1 : 2, kT0 + t);
    auto e = r.Tick(kT0 + t);
    all.insert(all.end(), e.begin(), e.end());
  }
  ASSERT_EQ(Kinds(all), std::vector<Kind>{Kind::kWarning});
  EXPECT_THAT(all[0].text, HasSubstr("two worker processes call themselves 'w'"));
  EXPECT_EQ(r.ReadyCount(), 1);
}

TEST(WorkerRegistryTest, WorkersOfAnotherProtocolGetNoTaskAndAreNamedOnce) {
  WorkerRegistry r = Make();
  auto future = Status("new");
  future.protocol = messages::kProtocol + 1;
  const auto events = r.OnStatus(future, 1, kT0);
  ASSERT_EQ(Kinds(events), std::vector<Kind>{Kind::kWarning});
  EXPECT_THAT(events[0].text, HasSubstr("worker new on host (pid 1) speaks dptune protocol 3"));
  EXPECT_TRUE(r.OnStatus(future, 1, kT0).empty());
  EXPECT_EQ(r.KnownCount(), 0);
  const auto old = r.OnLegacyWorker("old", "oldhost", 9);
  ASSERT_EQ(Kinds(old), std::vector<Kind>{Kind::kWarning});
  EXPECT_THAT(old[0].text, HasSubstr("speaks dptune protocol 1 (dptune 0.1)"));
  EXPECT_TRUE(r.OnLegacyWorker("old", "oldhost", 9).empty());
}

TEST(WorkerRegistryTest, AStuckHandshakeIsReportedOnceWithWhatIsMissing) {
  WorkerRegistry r = Make();
  (void)r.OnStatus(Status("w", false), 1, kT0);
  auto other = Status("w", false);
  other.ready_sessions = {12345};  // serves another coordinator
  (void)r.OnStatus(other, 1, kT0);
  (void)r.OnTaskPathMatched("w", kT0);
  EXPECT_TRUE(r.Tick(kT0 + 4s).empty());
  EXPECT_TRUE(r.AnyHandshakeInProgress());
  (void)r.OnStatus(other, 1, kT0 + 4500ms);
  const auto events = r.Tick(kT0 + 5s);
  ASSERT_EQ(Kinds(events), std::vector<Kind>{Kind::kWarning});
  EXPECT_THAT(events[0].text, HasSubstr("lists other coordinators' sessions, not this one"));
  EXPECT_EQ(r.ServingOthers(), 1);
  (void)r.OnStatus(other, 1, kT0 + 5500ms);
  EXPECT_TRUE(r.Tick(kT0 + 6s).empty());
  EXPECT_FALSE(r.AnyHandshakeInProgress());
}

}  // namespace
}  // namespace dptune::scheduling
