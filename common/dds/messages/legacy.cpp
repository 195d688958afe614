#include "common/dds/messages/legacy.hpp"

#include "common/dds/messages/endpoint_impl.hpp"
#include "common/dds/messages/limits.hpp"

namespace dptune::messages {

Status EncodeKey(const LegacyWorkerStatusMessage::Key& key, dptune_dds_WorkerStatus& out) {
  return dds::CopyString(out.worker_id, key.worker_id, "v1 worker_status worker_id");
}

Status Encode(const LegacyWorkerStatusMessage& m, dptune_dds_WorkerStatus& out) {
  if (Status s = EncodeKey({m.worker_id}, out); !s.ok()) return s;
  if (Status s = dds::CopyString(out.host, m.host, "v1 worker_status host"); !s.ok()) return s;
  out.pid = m.pid;
  out.slots = 1;
  out.state = dptune_dds_WORKER_IDLE;
  return Status::Ok();
}

LegacyWorkerStatusMessage::Key DecodeKey(const dptune_dds_WorkerStatus& s) {
  return {BoundedString(s.worker_id, sizeof s.worker_id)};
}

Expected<LegacyWorkerStatusMessage> Decode(const dptune_dds_WorkerStatus& s) {
  LegacyWorkerStatusMessage m;
  m.worker_id = BoundedString(s.worker_id, sizeof s.worker_id);
  m.host = BoundedString(s.host, sizeof s.host);
  m.pid = s.pid;
  if (m.worker_id.empty()) return Malformed("v1 worker_status worker_id", "empty");
  return m;
}

Status EncodeKey(const LegacyRunSpecMessage::Key& key, dptune_dds_RunSpec& out) {
  return dds::CopyString(out.run_id, key.run_id, "v1 run_spec run_id");
}

Status Encode(const LegacyRunSpecMessage& m, dptune_dds_RunSpec& out) {
  if (Status s = EncodeKey({m.run_id}, out); !s.ok()) return s;
  out.session = 1;
  return Status::Ok();
}

LegacyRunSpecMessage::Key DecodeKey(const dptune_dds_RunSpec& s) {
  return {BoundedString(s.run_id, sizeof s.run_id)};
}

Expected<LegacyRunSpecMessage> Decode(const dptune_dds_RunSpec& s) {
  LegacyRunSpecMessage m;
  m.run_id = BoundedString(s.run_id, sizeof s.run_id);
  if (m.run_id.empty()) return Malformed("v1 run_spec run_id", "empty");
  return m;
}

std::string VersionMismatch(const std::string& who, uint32_t theirs) {
  return who + " speaks dptune protocol " + std::to_string(theirs) +
         (theirs == 1 ? " (dptune 0.1)" : "") + ", this process protocol " +
         std::to_string(kProtocol) +
         ": they cannot work together; run the same dptune version on every host";
}

DPTUNE_INSTANTIATE_MESSAGE(LegacyWorkerStatusMessage)
DPTUNE_INSTANTIATE_MESSAGE(LegacyRunSpecMessage)

}  // namespace dptune::messages
