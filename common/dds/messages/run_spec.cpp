#include "common/dds/messages/run_spec.hpp"

#include "common/dds/messages/endpoint_impl.hpp"
#include "common/dds/messages/limits.hpp"
#include "common/dds/qos.hpp"

namespace dptune::messages {
namespace {

Status Check(const RunSpecMessage& m) {
  if (m.run_id.empty()) return Malformed("run_spec run_id", "empty");
  if (!dds::ValidatePartitionName(dds::RunPartition(m.run_id)).ok()) {
    return Malformed("run_spec run_id", "'" + m.run_id + "' is not a valid partition name suffix");
  }
  if (m.config.size() > kMaxConfig) {
    return Malformed("run_spec config", std::to_string(m.config.size()) +
                                            " bytes exceed the bound of " +
                                            std::to_string(kMaxConfig));
  }
  if (m.session == 0) return Malformed("run_spec session", "0");
  return Status::Ok();
}

}  // namespace

Status EncodeKey(const RunSpecMessage::Key& key, dptune_v2_RunSpec& out) {
  return dds::CopyString(out.run_id, key.run_id, "run_spec run_id");
}

Status Encode(const RunSpecMessage& m, dptune_v2_RunSpec& out) {
  if (Status s = Check(m); !s.ok()) return s;
  if (Status s = EncodeKey({m.run_id}, out); !s.ok()) return s;
  out.protocol = m.protocol;
  out.spec_hash = m.spec_hash;
  out.created_unix_ms = m.created_unix_ms;
  out.session = m.session;
  return dds::AssignSequence(
      out.config,
      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(m.config.data()), m.config.size()),
      dptune_v2_MAX_CONFIG, "run_spec config");
}

RunSpecMessage::Key DecodeKey(const dptune_v2_RunSpec& s) {
  return {BoundedString(s.run_id, sizeof s.run_id)};
}

Expected<RunSpecMessage> Decode(const dptune_v2_RunSpec& s) {
  RunSpecMessage m;
  auto id = ReceivedString(s.run_id, "run_spec run_id", true);
  if (!id.ok()) return id.status();
  m.run_id = std::move(*id);
  m.protocol = s.protocol;
  m.spec_hash = s.spec_hash;
  m.created_unix_ms = s.created_unix_ms;
  m.session = s.session;
  auto config = ReceivedSpan(s.config, dptune_v2_MAX_CONFIG, "run_spec config");
  if (!config.ok()) return config.status();
  m.config.assign(reinterpret_cast<const char*>(config->data()), config->size());
  if (Status st = Check(m); !st.ok()) return st;
  return m;
}

DPTUNE_INSTANTIATE_MESSAGE(RunSpecMessage)

}  // namespace dptune::messages
