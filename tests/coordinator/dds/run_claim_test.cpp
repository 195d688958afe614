// One live coordinator per run id (issue 12, class 1): the claim decision as a table.
#include "coordinator/dds/run_claim.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace dptune::scheduling {
namespace {

using messages::RunState;
using ::testing::HasSubstr;

messages::RunStatusMessage StatusOf(const std::string& run_id, RunState state,
                                    const std::string& host, int32_t pid) {
  messages::RunStatusMessage m;
  m.run_id = run_id;
  m.state = state;
  m.host = host;
  m.pid = pid;
  m.iteration = 7;
  m.max_iterations = 200;
  m.results_dir = "/data/r1";
  return m;
}

Claimant Me() {
  Claimant me;
  me.run_id = "r1";
  me.domain = 3;
  me.host = "here";
  me.pid = 100;
  me.local_process_gone = [](int64_t pid) { return pid == 666; };  // 666 was killed
  return me;
}

struct Case {
  const char* name;
  messages::RunStatusMessage seen;
  const char* refusal;  ///< nullptr: the run id is free
};

TEST(RunClaimTest, OnlyALiveOtherCoordinatorOfTheRunIdRefuses) {
  const std::vector<Case> cases = {
      {"another run", StatusOf("r2", RunState::kRunning, "there", 5), nullptr},
      {"finished", StatusOf("r1", RunState::kFinished, "there", 5), nullptr},
      {"failed", StatusOf("r1", RunState::kFailed, "there", 5), nullptr},
      {"interrupted", StatusOf("r1", RunState::kInterrupted, "there", 5), nullptr},
      {"myself", StatusOf("r1", RunState::kRunning, "here", 100), nullptr},
      {"killed here", StatusOf("r1", RunState::kRunning, "here", 666), nullptr},
      {"alive here", StatusOf("r1", RunState::kRunning, "here", 101),
       "run r1 is live on DDS domain 3: its coordinator is pid 101 on host here (running, "
       "iteration 7 of 200, results in /data/r1). Choose another --run-id, or stop that "
       "coordinator first"},
      {"starting elsewhere", StatusOf("r1", RunState::kStarting, "there", 100),
       "its coordinator is pid 100 on host there (starting, results in /data/r1)"},
      {"running elsewhere, same pid as a killed local one",
       StatusOf("r1", RunState::kRunning, "there", 666), "forgotten once its DDS participant lease"},
  };
  for (const Case& c : cases) {
    const Status s = CheckRunIdFree({c.seen}, Me());
    if (c.refusal == nullptr) {
      EXPECT_TRUE(s.ok()) << c.name << ": " << s.message();
      continue;
    }
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.name;
    EXPECT_THAT(s.message(), HasSubstr(c.refusal)) << c.name;
  }
}

TEST(RunClaimTest, ALocalRefusalSaysNothingOfLeases) {
  const Status s = CheckRunIdFree({StatusOf("r1", RunState::kRunning, "here", 101)}, Me());
  EXPECT_THAT(s.message(), ::testing::Not(HasSubstr("lease")));
  EXPECT_TRUE(CheckRunIdFree({}, Me()).ok());
}

}  // namespace
}  // namespace dptune::scheduling
