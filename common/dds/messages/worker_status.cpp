#include "common/dds/messages/worker_status.hpp"

#include <algorithm>

#include "common/dds/messages/endpoint_impl.hpp"
#include "common/dds/messages/limits.hpp"
#include "common/dds/qos.hpp"

namespace dptune::messages {
namespace {

Status Check(const WorkerStatusMessage& m) {
  if (m.worker_id.empty()) return Malformed("worker_status worker_id", "empty");
  if (!dds::ValidatePartitionName(dds::WorkerPartition(m.worker_id)).ok()) {
    return Malformed("worker_status worker_id", "'" + m.worker_id +
                                                    "' is not a valid partition name suffix");
  }
  if (m.threads < 1 || m.threads > kMaxThreads) {
    return Malformed("worker_status threads", std::to_string(m.threads) + ", allowed 1.." +
                                                  std::to_string(kMaxThreads));
  }
  if (m.slots < 1 || m.slots > kMaxSlots) {
    return Malformed("worker_status slots",
                     std::to_string(m.slots) + ", allowed 1.." + std::to_string(kMaxSlots));
  }
  if (m.ready_sessions.size() > kMaxReadySessions) {
    return Malformed("worker_status ready_sessions",
                     std::to_string(m.ready_sessions.size()) + " entries, the bound is " +
                         std::to_string(kMaxReadySessions));
  }
  if (std::find(m.ready_sessions.begin(), m.ready_sessions.end(), 0u) != m.ready_sessions.end()) {
    return Malformed("worker_status ready_sessions", "lists session 0");
  }
  return Status::Ok();
}

}  // namespace

std::string_view ToString(WorkerState state) {
  switch (state) {
    case WorkerState::kIdle: return "idle";
    case WorkerState::kBusy: return "busy";
    case WorkerState::kLeaving: return "leaving";
  }
  return "unknown";
}

bool WorkerStatusMessage::Lists(uint64_t session) const {
  return std::find(ready_sessions.begin(), ready_sessions.end(), session) != ready_sessions.end();
}

Status EncodeKey(const WorkerStatusMessage::Key& key, dptune_v2_WorkerStatus& out) {
  return dds::CopyString(out.worker_id, key.worker_id, "worker_status worker_id");
}

Status Encode(const WorkerStatusMessage& m, dptune_v2_WorkerStatus& out) {
  if (Status s = Check(m); !s.ok()) return s;
  if (Status s = EncodeKey({m.worker_id}, out); !s.ok()) return s;
  out.protocol = m.protocol;
  if (Status s = dds::CopyString(out.host, std::string_view(m.host).substr(0, kMaxId),
                                 "worker_status host");
      !s.ok()) {
    return s;
  }
  out.pid = m.pid;
  out.threads = m.threads;
  out.slots = m.slots;
  out.busy = m.busy;
  out.jobs_done = m.jobs_done;
  switch (m.state) {
    case WorkerState::kIdle: out.state = dptune_v2_WORKER_IDLE; break;
    case WorkerState::kBusy: out.state = dptune_v2_WORKER_BUSY; break;
    case WorkerState::kLeaving: out.state = dptune_v2_WORKER_LEAVING; break;
  }
  out.updated_unix_ms = m.updated_unix_ms;
  return dds::AssignSequence(out.ready_sessions, std::span<const uint64_t>(m.ready_sessions),
                             dptune_v2_MAX_READY_SESSIONS, "worker_status ready_sessions");
}

WorkerStatusMessage::Key DecodeKey(const dptune_v2_WorkerStatus& s) {
  return {BoundedString(s.worker_id, sizeof s.worker_id)};
}

Expected<WorkerStatusMessage> Decode(const dptune_v2_WorkerStatus& s) {
  WorkerStatusMessage m;
  auto id = ReceivedString(s.worker_id, "worker_status worker_id", true);
  if (!id.ok()) return id.status();
  auto host = ReceivedString(s.host, "worker_status host", false);
  if (!host.ok()) return host.status();
  m.worker_id = std::move(*id);
  m.host = std::move(*host);
  m.protocol = s.protocol;
  m.pid = s.pid;
  m.threads = s.threads;
  m.slots = s.slots;
  m.busy = s.busy;
  m.jobs_done = s.jobs_done;
  switch (RawEnum(s.state)) {
    case dptune_v2_WORKER_IDLE: m.state = WorkerState::kIdle; break;
    case dptune_v2_WORKER_BUSY: m.state = WorkerState::kBusy; break;
    case dptune_v2_WORKER_LEAVING: m.state = WorkerState::kLeaving; break;
    default:
      return Malformed("worker_status state",
                       std::to_string(RawEnum(s.state)) + " is outside the WorkerState enum");
  }
  m.updated_unix_ms = s.updated_unix_ms;
  auto ready = ReceivedSequence(s.ready_sessions, dptune_v2_MAX_READY_SESSIONS,
                                "worker_status ready_sessions");
  if (!ready.ok()) return ready.status();
  m.ready_sessions = std::move(*ready);
  if (Status st = Check(m); !st.ok()) return st;
  return m;
}

DPTUNE_INSTANTIATE_MESSAGE(WorkerStatusMessage)

}  // namespace dptune::messages
