#include "common/dds/messages/task.hpp"

#include <cmath>
#include <unordered_set>

#include "common/dds/messages/endpoint_impl.hpp"
#include "common/dds/messages/limits.hpp"

namespace dptune::messages {
namespace {

// The rules of a Task, checked on both sides: Encode refuses what Decode would.
Status Check(const TaskMessage& m) {
  if (m.run_id.empty()) return Malformed("task run_id", "empty");
  if (m.worker_id.empty()) return Malformed("task worker_id", "empty");
  if (m.task_id == 0) return Malformed("task task_id", "0");
  if (m.session == 0) return Malformed("task session", "0");
  if (m.dimension < 1 || m.dimension > kMaxGains) {
    return Malformed("task dimension", std::to_string(m.dimension) + ", allowed 1.." +
                                           std::to_string(kMaxGains));
  }
  if (m.jobs.empty() || m.jobs.size() > kMaxBatch) {
    return Malformed("task jobs", std::to_string(m.jobs.size()) + " jobs, allowed 1.." +
                                      std::to_string(kMaxBatch));
  }
  if (m.gains.size() != m.jobs.size() * m.dimension) {
    return Malformed("task gains", std::to_string(m.gains.size()) + " values for " +
                                       std::to_string(m.jobs.size()) + " jobs of " +
                                       std::to_string(m.dimension));
  }
  for (double g : m.gains) {
    if (!std::isfinite(g)) return Malformed("task gains", "a value is not finite");
  }
  std::unordered_set<uint64_t> ids;
  for (const TaskMessage::Job& j : m.jobs) {
    if (j.job_id == 0) return Malformed("task job_id", "0");
    if (!ids.insert(j.job_id).second) {
      return Malformed("task job_id", std::to_string(j.job_id) + " appears twice");
    }
    if (std::isnan(j.cost_bound) || j.cost_bound < 0) {
      return Malformed("task cost_bound", "job " + std::to_string(j.job_id) + ": " +
                                              std::to_string(j.cost_bound));
    }
  }
  return Status::Ok();
}

}  // namespace

Status EncodeKey(const TaskMessage::Key& key, dptune_v2_Task& out) {
  if (Status s = dds::CopyString(out.run_id, key.run_id, "task run_id"); !s.ok()) return s;
  return dds::CopyString(out.worker_id, key.worker_id, "task worker_id");
}

Status Encode(const TaskMessage& m, dptune_v2_Task& out) {
  if (Status s = Check(m); !s.ok()) return s;
  if (Status s = EncodeKey({m.run_id, m.worker_id}, out); !s.ok()) return s;
  out.task_id = m.task_id;
  out.spec_hash = m.spec_hash;
  out.session = m.session;
  out.dimension = m.dimension;
  std::vector<dptune_v2_Job> jobs(m.jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    jobs[i].job_id = m.jobs[i].job_id;
    jobs[i].attempt = m.jobs[i].attempt;
    jobs[i].scenario = m.jobs[i].scenario;
    jobs[i].cost_bound = m.jobs[i].cost_bound;
  }
  if (Status s = dds::AssignSequence(out.jobs, std::span<const dptune_v2_Job>(jobs),
                                     dptune_v2_MAX_BATCH, "task jobs");
      !s.ok()) {
    return s;
  }
  return dds::AssignSequence(out.gains, std::span<const double>(m.gains),
                             dptune_v2_MAX_BATCH_GAINS, "task gains");
}

TaskMessage::Key DecodeKey(const dptune_v2_Task& s) {
  return {BoundedString(s.run_id, sizeof s.run_id), BoundedString(s.worker_id, sizeof s.worker_id)};
}

Expected<TaskMessage> Decode(const dptune_v2_Task& s) {
  TaskMessage m;
  auto run = ReceivedString(s.run_id, "task run_id", true);
  if (!run.ok()) return run.status();
  auto worker = ReceivedString(s.worker_id, "task worker_id", true);
  if (!worker.ok()) return worker.status();
  m.run_id = std::move(*run);
  m.worker_id = std::move(*worker);
  m.task_id = s.task_id;
  m.spec_hash = s.spec_hash;
  m.session = s.session;
  m.dimension = s.dimension;
  auto jobs = ReceivedSpan(s.jobs, dptune_v2_MAX_BATCH, "task jobs");
  if (!jobs.ok()) return jobs.status();
  auto gains = ReceivedSequence(s.gains, dptune_v2_MAX_BATCH_GAINS, "task gains");
  if (!gains.ok()) return gains.status();
  m.jobs.reserve(jobs->size());
  for (const dptune_v2_Job& j : *jobs) {
    m.jobs.push_back({j.job_id, j.attempt, j.scenario, j.cost_bound});
  }
  m.gains = std::move(*gains);
  if (Status st = Check(m); !st.ok()) return st;
  return m;
}

DPTUNE_INSTANTIATE_MESSAGE(TaskMessage)

}  // namespace dptune::messages
