#pragma once
/// Blocking with a timeout on reader data and guard conditions.

#include <chrono>
#include <cstdint>
#include <vector>

#include <dds/dds.h>

#include "common/dds/entity.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/reader.hpp"
#include "common/status.hpp"

namespace dptune::dds {

/// A condition the application triggers (e.g. from a signal-handling thread to wake a waiter).
class GuardCondition {
 public:
  static Expected<GuardCondition> Create(const Participant& participant);
  static Expected<GuardCondition> Create(Participant&&) = delete;
  Status Trigger() const;
  /// Clears the trigger (a waitset keeps waking up while it is set).
  Status Reset() const;
  dds_entity_t handle() const { return entity_.handle(); }

 private:
  explicit GuardCondition(Entity e) : entity_(std::move(e)) {}
  Entity entity_;
};

/// Move-only waitset. Conditions are level-triggered: a reader's condition keeps firing while the
/// reader holds samples, so Take them before waiting again.
class WaitSet {
 public:
  static Expected<WaitSet> Create(const Participant& participant);
  static Expected<WaitSet> Create(Participant&&) = delete;

  /// Wakes Wait when reader holds any sample (including key-only dispose/no-writers samples);
  /// Wait then reports token. The read condition is owned by this waitset.
  /// reader: a dds::Reader<T>, or anything else with the handle() of a reader.
  template <typename R>
  Status AttachReader(const R& reader, intptr_t token) {
    return AttachReadCondition(reader.handle(), token);
  }
  /// Wakes Wait when the set of writers matched by reader changes (its subscription-matched
  /// status); Wait then reports token. Sets the reader's status mask to that status alone.
  /// Level-triggered too: read MatchedWriterCount() after each wake-up, or Wait keeps firing.
  template <typename R>
  Status AttachMatched(const R& reader, intptr_t token) {
    return AttachStatus(reader.handle(), DDS_SUBSCRIPTION_MATCHED_STATUS, token);
  }
  /// guard must outlive its attachment (or be detached first).
  Status AttachGuard(const GuardCondition& guard, intptr_t token);
  Status Detach(dds_entity_t condition);

  /// Blocks up to timeout; returns the tokens of the conditions that fired (empty on timeout).
  Expected<std::vector<intptr_t>> Wait(std::chrono::nanoseconds timeout) const;

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  explicit WaitSet(Entity e) : entity_(std::move(e)) {}
  Status AttachReadCondition(dds_entity_t reader, intptr_t token);
  Status AttachStatus(dds_entity_t entity, uint32_t mask, intptr_t token);

  std::vector<Entity> conditions_;  // read conditions owned here; deleted after the waitset
  Entity entity_;
};

}  // namespace dptune::dds
