#pragma once
/// The protocol layer (docs/dds.md): one plain struct per topic with one Encode and one validating
/// Decode (task.hpp, result.hpp, worker_status.hpp, run_spec.hpp, run_status.hpp; legacy.hpp for
/// protocol 1), and typed endpoints that write and read those structs. Only the codec sources of
/// this folder include the idlc-generated header; everything else sees the structs.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/dds/participant.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/reader.hpp"
#include "common/dds/topic.hpp"
#include "common/dds/writer.hpp"
#include "common/status.hpp"

// The generated C types (idl/dptune.idl, idl/dptune_v1.idl), declared only.
struct dptune_v2_Task;
struct dptune_v2_Result;
struct dptune_v2_WorkerStatus;
struct dptune_v2_RunSpec;
struct dptune_v2_RunStatus;
struct dptune_dds_WorkerStatus;
struct dptune_dds_RunSpec;

namespace dptune::messages {

/// The wire type of message M: Wire<TaskMessage>::Type is dptune_v2_Task (each message header
/// specialises it).
template <typename M>
struct Wire;

template <typename M>
using TopicOf = dds::Topic<typename Wire<M>::Type>;

/// The topic of M on participant under its protocol name (e.g. "dptune_v2_Task"), or under name
/// (tests use unique names). Fails with the DDS error, e.g. NOT_ALLOWED_BY_SECURITY for an
/// identity without a grant for it.
template <typename M>
Expected<TopicOf<M>> CreateTopic(const dds::Participant& participant, const std::string& name = "");

/// Writes messages M, each encoded by its codec. Move-only; dies with its publisher and topic.
template <typename M>
class MessageWriter {
 public:
  using WireType = typename Wire<M>::Type;
  static Expected<MessageWriter> Create(const dds::Publisher& publisher, const TopicOf<M>& topic,
                                        const dds::Qos& qos);
  static Expected<MessageWriter> Create(dds::Publisher&&, const TopicOf<M>&, const dds::Qos&) = delete;

  /// Encodes (failing on a value its codec refuses: an over-long string, too many jobs) and
  /// writes; a reliable write that cannot be delivered within max_blocking gives kTimeout.
  Status Write(const M& message) const;
  /// Disposes the instance of key (M's key fields).
  Status Dispose(const typename M::Key& key) const;

  Expected<uint32_t> MatchedReaders() const { return writer_.MatchedReaders(); }
  Expected<std::vector<std::string>> MatchedReaderUserData() const {
    return writer_.MatchedReaderUserData();
  }
  Status WaitForReaders(uint32_t count, std::chrono::milliseconds timeout) const {
    return writer_.WaitForReaders(count, timeout);
  }
  dds_entity_t handle() const { return writer_.handle(); }

 private:
  explicit MessageWriter(dds::Writer<WireType> writer) : writer_(std::move(writer)) {}
  dds::Writer<WireType> writer_;
};

/// Reads messages M: every sample is decoded (validated) before anyone sees it. Move-only.
template <typename M>
class MessageReader {
 public:
  using WireType = typename Wire<M>::Type;
  using Key = typename M::Key;
  /// A received sample: the message, or the Status of why its codec refused it (for counters and
  /// logs: a refused sample never reaches the caller as a message).
  using OnMessage = std::function<void(Expected<M>, const dds::SampleMeta&)>;
  /// An instance that is no longer alive (disposed, or without writers): its key.
  using OnInstance = std::function<void(const Key&, const dds::SampleMeta&)>;

  static Expected<MessageReader> Create(const dds::Subscriber& subscriber,
                                        const TopicOf<M>& topic, const dds::Qos& qos);
  static Expected<MessageReader> Create(dds::Subscriber&&, const TopicOf<M>&, const dds::Qos&) = delete;

  /// Takes up to max samples; on_message for each sample with data, on_instance once per instance
  /// that is not alive. Returns the number of samples taken.
  Expected<size_t> Take(const OnMessage& on_message, const OnInstance& on_instance,
                        size_t max = 256) const;
  /// As Take, but leaves the samples in the reader.
  Expected<size_t> Read(const OnMessage& on_message, const OnInstance& on_instance,
                        size_t max = 256) const;

  Expected<uint32_t> MatchedWriters() const { return reader_.MatchedWriters(); }
  Expected<dds::MatchCount> MatchedWriterCount() const { return reader_.MatchedWriterCount(); }
  Expected<std::vector<std::string>> MatchedWriterUserData() const {
    return reader_.MatchedWriterUserData();
  }
  Status WaitForWriters(uint32_t count, std::chrono::milliseconds timeout) const {
    return reader_.WaitForWriters(count, timeout);
  }
  dds_entity_t handle() const { return reader_.handle(); }

 private:
  explicit MessageReader(dds::Reader<WireType> reader) : reader_(std::move(reader)) {}
  dds::Reader<WireType> reader_;
};

/// Reads a bounded C string that may lack its NUL (stops at the first NUL or at n).
std::string BoundedString(const char* s, size_t n);

/// A field error of a received sample: "<what>: <detail>".
Status Malformed(const std::string& what, const std::string& detail);

}  // namespace dptune::messages
