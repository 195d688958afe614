#pragma once
/// WorkerStatus (worker -> everyone, default partition): heartbeat, capacity and the handshake.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/dds/messages/wire.hpp"
#include "common/status.hpp"

namespace dptune::messages {

enum class WorkerState { kIdle, kBusy, kLeaving };

/// "idle", "busy", "leaving".
std::string_view ToString(WorkerState state);

struct WorkerStatusMessage {
  struct Key {
    std::string worker_id;
  };
  std::string worker_id;   ///< a valid partition name suffix (dds::WorkerPartition)
  uint32_t protocol = 0;   ///< the worker's kProtocol
  std::string host;
  int32_t pid = 0;
  uint32_t threads = 1;    ///< episode threads, 1..kMaxThreads
  uint32_t slots = 1;      ///< jobs it accepts in hand, 1..kMaxSlots
  uint32_t busy = 0;       ///< jobs in hand
  uint64_t jobs_done = 0;
  WorkerState state = WorkerState::kIdle;
  int64_t updated_unix_ms = 0;
  /// The coordinator sessions it is ready for (the handshake, docs/dds.md): sorted, no zeros.
  std::vector<uint64_t> ready_sessions;

  bool Lists(uint64_t session) const;
};

Status Encode(const WorkerStatusMessage& m, dptune_v2_WorkerStatus& out);
Status EncodeKey(const WorkerStatusMessage::Key& key, dptune_v2_WorkerStatus& out);
/// Checks every field: the id not empty and a valid partition name, threads 1..kMaxThreads,
/// slots 1..kMaxSlots, a state in the enum (read as its integer), at most kMaxReadySessions
/// ready sessions, none 0. Any protocol decodes: the registry decides what it does with it.
Expected<WorkerStatusMessage> Decode(const dptune_v2_WorkerStatus& s);
WorkerStatusMessage::Key DecodeKey(const dptune_v2_WorkerStatus& s);

template <>
struct Wire<WorkerStatusMessage> {
  using Type = dptune_v2_WorkerStatus;
};
using WorkerStatusWriter = MessageWriter<WorkerStatusMessage>;
using WorkerStatusReader = MessageReader<WorkerStatusMessage>;

}  // namespace dptune::messages
