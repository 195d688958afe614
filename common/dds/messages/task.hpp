#pragma once
/// Task (coordinator -> one worker): a batch of jobs, each one episode (a candidate in one
/// scenario) of one run.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/dds/messages/wire.hpp"
#include "common/status.hpp"

namespace dptune::messages {

struct TaskMessage {
  struct Key {
    std::string run_id;
    std::string worker_id;
  };
  struct Job {
    uint64_t job_id = 0;   ///< unique within the coordinator session, never 0
    uint32_t attempt = 0;  ///< 0 on first issue
    uint32_t scenario = 0;
    double cost_bound = 0;  ///< the episode may stop once its running cost reaches it (+inf: no)
  };

  std::string run_id;
  std::string worker_id;
  uint64_t task_id = 0;   ///< unique within the session, never 0
  uint64_t spec_hash = 0;
  uint64_t session = 0;   ///< never 0
  uint32_t dimension = 0; ///< gains per job, 1..kMaxGains
  std::vector<Job> jobs;  ///< 1..kMaxBatch, distinct job ids
  std::vector<double> gains;  ///< jobs.size() * dimension finite values, job after job

  /// The gains of jobs[i].
  std::span<const double> GainsOf(size_t i) const {
    return std::span<const double>(gains).subspan(i * dimension, dimension);
  }
};

/// Fails (naming the field) on a message that Decode would refuse.
Status Encode(const TaskMessage& m, dptune_v2_Task& out);
Status EncodeKey(const TaskMessage::Key& key, dptune_v2_Task& out);
/// Checks every field: ids bounded and not empty, task id and session not 0, dimension
/// 1..kMaxGains, 1..kMaxBatch jobs with distinct non-zero ids, gains of exactly jobs x dimension
/// finite values, cost bounds not NaN nor negative.
Expected<TaskMessage> Decode(const dptune_v2_Task& s);
TaskMessage::Key DecodeKey(const dptune_v2_Task& s);

template <>
struct Wire<TaskMessage> {
  using Type = dptune_v2_Task;
};
using TaskWriter = MessageWriter<TaskMessage>;
using TaskReader = MessageReader<TaskMessage>;

}  // namespace dptune::messages
