#pragma once
/// QoS profiles of the dptune topics (DESIGN.md "Distribution over DDS", DDS-NOTES.md).
///
/// All topics are reliable and keyed. The task path never uses KEEP_ALL on a writer: a dead
/// reader never acknowledges, and a KEEP_ALL writer shared by all workers then blocks every write
/// until the participant lease expires (DDS-NOTES.md "The stall to avoid"). Tasks go through one
/// writer per worker partition with KEEP_LAST history instead.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <dds/dds.h>

#include "common/status.hpp"

namespace dptune::dds {

/// Owning dds_qos_t, move-only. Setters return *this for chaining.
class Qos {
 public:
  Qos();
  ~Qos();
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;

  const dds_qos_t* get() const { return qos_; }

  Qos& Reliable(std::chrono::milliseconds max_blocking);
  Qos& BestEffort();
  Qos& KeepLast(int32_t depth);
  Qos& KeepAll();
  Qos& Volatile();
  Qos& TransientLocal();
  Qos& AutomaticLiveliness(std::chrono::milliseconds lease);
  Qos& AutodisposeUnregistered(bool on);
  /// Partition names; validate them with ValidatePartitionName first.
  Qos& Partitions(const std::vector<std::string>& names);

 private:
  friend Status WithUserData(Qos& qos, std::string_view bytes);
  dds_qos_t* qos_ = nullptr;
};

/// Longest USER_DATA WithUserData sets: it travels in every discovery message of the entity.
inline constexpr size_t kMaxUserData = 256;

/// Sets the USER_DATA policy of qos to bytes (an entity created with it announces them in
/// discovery; the remote side reads them from the matched endpoint, see
/// Reader::MatchedWriterUserData). Fails on more than kMaxUserData bytes or a moved-from qos.
Status WithUserData(Qos& qos, std::string_view bytes);

/// The USER_DATA of a coordinator's Task writers and Result reader (the handshake, docs/dds.md
/// "Handshake"): its session as exactly 16 lowercase hex digits (most significant first), e.g.
/// "00c0ffee00c0ffee". Text rather than 8 raw bytes: no byte order to agree on, and readable in
/// Cyclone's traces.
std::string SessionUserData(uint64_t session);
/// The session in such USER_DATA; fails unless it is exactly 16 lowercase hex digits of a
/// non-zero value (an endpoint without user data, or not a dptune coordinator's).
Expected<uint64_t> ParseSessionUserData(std::string_view bytes);

/// Longest a reliable write may block before it returns kTimeout.
inline constexpr std::chrono::milliseconds kMaxBlocking{100};
/// History depth of the Task and Result writers. Their key is (run id, worker id): one instance
/// holds every open task of a worker (and every unacknowledged result of a run on a worker), so
/// the depth is also the coordinator's limit of open tasks per worker
/// (TaskScheduler::Options::max_tasks_per_worker): keep-last then never replaces a task or a
/// result before the reader has it.
inline constexpr int32_t kTaskDepth = 16;
/// WorkerStatus liveliness lease: loss seen in 0.23-0.91 s (DDS-NOTES.md). Workers should rewrite
/// their status every lease/2 so a resumed (SIGSTOPped) worker becomes alive again.
inline constexpr std::chrono::milliseconds kWorkerLease{1000};

/// Task writer (coordinator, one per worker partition): reliable, volatile, KEEP_LAST depth.
Qos TaskWriterQos(int32_t depth = kTaskDepth);
/// Task reader (worker): reliable, volatile, KEEP_ALL (it takes everything; never blocks a writer
/// because the writer side is KEEP_LAST).
Qos TaskReaderQos();
/// Result writer (worker): reliable, volatile, KEEP_LAST depth per task instance.
Qos ResultWriterQos(int32_t depth = kTaskDepth);
/// Result reader (coordinator): reliable, volatile, KEEP_ALL.
Qos ResultReaderQos();
/// WorkerStatus writer: reliable, transient-local, KEEP_LAST 1, AUTOMATIC liveliness with the
/// given lease, autodispose on (a lost worker's instance goes NOT_ALIVE_DISPOSED).
Qos WorkerStatusWriterQos(std::chrono::milliseconds lease = kWorkerLease);
/// WorkerStatus reader: reliable, transient-local, KEEP_LAST 1; requests no particular lease (any
/// offered lease matches; the writer's lease drives detection).
Qos WorkerStatusReaderQos();
/// RunSpec and RunStatus, both sides: reliable, transient-local, KEEP_LAST 1, so late joiners get
/// the current sample (while its writer lives: 0.10.2 has no durability service).
Qos RunSpecQos();
Qos RunStatusQos();
/// A QoS holding only a partition list, for publishers and subscribers.
Qos PartitionQos(const std::vector<std::string>& names);

/// Partition names must be non-empty, at most 127 characters, printable, and free of the DDS
/// wildcard characters * ? [ ] \ (a worker id with '*' would otherwise match other workers).
Status ValidatePartitionName(std::string_view name);
/// "dptune.run.<run_id>": the partition of everything belonging to one run.
std::string RunPartition(std::string_view run_id);
/// "dptune.worker.<worker_id>": a worker's task partition.
std::string WorkerPartition(std::string_view worker_id);

}  // namespace dptune::dds
