#pragma once
/// RunSpec (coordinator -> everyone, transient-local): a run's episode spec and its coordinator's
/// session.

#include <cstdint>
#include <string>

#include "common/dds/messages/wire.hpp"
#include "common/status.hpp"

namespace dptune::messages {

struct RunSpecMessage {
  struct Key {
    std::string run_id;
  };
  std::string run_id;      ///< a valid partition name suffix (dds::RunPartition)
  uint32_t protocol = 0;   ///< the coordinator's kProtocol
  uint64_t spec_hash = 0;  ///< the config's hash (ConfigHash)
  std::string config;      ///< the serialised dptune.pb.RunConfig, at most kMaxConfig bytes
  int64_t created_unix_ms = 0;
  uint64_t session = 0;    ///< never 0
};

Status Encode(const RunSpecMessage& m, dptune_v2_RunSpec& out);
Status EncodeKey(const RunSpecMessage::Key& key, dptune_v2_RunSpec& out);
/// Checks the framing: the run id not empty and a valid partition name, the config within its
/// bound, the session not 0. Whether the config parses and matches its hash is the worker's to
/// check (it answers the run's tasks with the reason).
Expected<RunSpecMessage> Decode(const dptune_v2_RunSpec& s);
RunSpecMessage::Key DecodeKey(const dptune_v2_RunSpec& s);

template <>
struct Wire<RunSpecMessage> {
  using Type = dptune_v2_RunSpec;
};
using RunSpecWriter = MessageWriter<RunSpecMessage>;
using RunSpecReader = MessageReader<RunSpecMessage>;

}  // namespace dptune::messages
