#pragma once
/// Protocol 1 (dptune 0.1, idl/dptune_v1.idl): its announcements, read only to recognise an older
/// peer on the domain and say so. A protocol-1 worker cannot serve a protocol-2 coordinator, nor
/// the other way round (their data topics differ): without this, each would wait for the other in
/// silence.

#include <cstdint>
#include <string>

#include "common/dds/messages/wire.hpp"
#include "common/status.hpp"

namespace dptune::messages {

/// A protocol-1 WorkerStatus: who it is.
struct LegacyWorkerStatusMessage {
  struct Key {
    std::string worker_id;
  };
  std::string worker_id;
  std::string host;
  int32_t pid = 0;
};

/// A protocol-1 RunSpec: which run.
struct LegacyRunSpecMessage {
  struct Key {
    std::string run_id;
  };
  std::string run_id;
};

Status Encode(const LegacyWorkerStatusMessage& m, dptune_dds_WorkerStatus& out);
Status EncodeKey(const LegacyWorkerStatusMessage::Key& key, dptune_dds_WorkerStatus& out);
Expected<LegacyWorkerStatusMessage> Decode(const dptune_dds_WorkerStatus& s);
LegacyWorkerStatusMessage::Key DecodeKey(const dptune_dds_WorkerStatus& s);

Status Encode(const LegacyRunSpecMessage& m, dptune_dds_RunSpec& out);
Status EncodeKey(const LegacyRunSpecMessage::Key& key, dptune_dds_RunSpec& out);
Expected<LegacyRunSpecMessage> Decode(const dptune_dds_RunSpec& s);
LegacyRunSpecMessage::Key DecodeKey(const dptune_dds_RunSpec& s);

template <>
struct Wire<LegacyWorkerStatusMessage> {
  using Type = dptune_dds_WorkerStatus;
};
template <>
struct Wire<LegacyRunSpecMessage> {
  using Type = dptune_dds_RunSpec;
};
using LegacyWorkerStatusReader = MessageReader<LegacyWorkerStatusMessage>;
using LegacyRunSpecReader = MessageReader<LegacyRunSpecMessage>;

/// "<who> speaks dptune protocol 1 (dptune 0.1), this process protocol 2: ..." for the logs.
std::string VersionMismatch(const std::string& who, uint32_t theirs);

}  // namespace dptune::messages
