#include "common/dds/participant.hpp"

#include <map>
#include <mutex>

#include "common/field_error.hpp"
#include "common/dds/qos.hpp"
#include "common/dds/retcode.hpp"
#include "common/logging.hpp"

namespace dptune::dds {

struct Participant::Domain {
  Entity entity;
  std::string config;
};

namespace {

// Recursive: the last reference to a Domain may drop while the registry is locked, and its deleter
// locks too (so that a domain being deleted is never re-created concurrently).
std::recursive_mutex& RegistryMutex() {
  static std::recursive_mutex m;
  return m;
}
std::map<uint32_t, std::weak_ptr<Participant::Domain>>& Registry() {
  static std::map<uint32_t, std::weak_ptr<Participant::Domain>> r;
  return r;
}

Expected<std::shared_ptr<Participant::Domain>> AcquireDomain(uint32_t id, const std::string& config) {
  std::lock_guard lock(RegistryMutex());
  auto& slot = Registry()[id];
  if (auto existing = slot.lock()) {
    if (existing->config != config) {
      return InvalidArgument("DDS domain " + std::to_string(id) +
                             " already exists in this process with a different config");
    }
    return existing;
  }
  const dds_entity_t d = dds_create_domain(id, config.c_str());
  if (d < 0) {
    Status s = FromRetcode(d, "dds_create_domain(" + std::to_string(id) + ")");
    if (d == DDS_RETCODE_PRECONDITION_NOT_MET) {
      s = s.WithContext("domain created implicitly (a participant without config) in this process");
    }
    return s;
  }
  std::shared_ptr<Participant::Domain> domain(
      new Participant::Domain{Entity(d), config}, [](Participant::Domain* dom) {
        std::lock_guard inner(RegistryMutex());
        delete dom;
      });
  slot = domain;
  return domain;
}

Expected<Entity> CreateWithPartitions(dds_entity_t participant, bool publisher,
                                      const std::vector<std::string>& partitions) {
  for (const auto& p : partitions) {
    if (Status s = ValidatePartitionName(p); !s.ok()) return s;
  }
  Qos qos;
  if (!partitions.empty()) qos.Partitions(partitions);
  const dds_entity_t e = publisher ? dds_create_publisher(participant, qos.get(), nullptr)
                                   : dds_create_subscriber(participant, qos.get(), nullptr);
  if (e < 0) return FromRetcode(e, publisher ? "dds_create_publisher" : "dds_create_subscriber");
  return Entity(e);
}

}  // namespace

Status ParticipantOptions::Validate() const {
  if (domain_id > 232) {
    return FieldError("domain_id", std::to_string(domain_id), "must be <= 232 (RTPS port mapping)");
  }
  return Status::Ok();
}

Expected<Participant> Participant::Create(const ParticipantOptions& options) {
  if (Status s = options.Validate(); !s.ok()) return s;
  std::shared_ptr<Domain> domain;
  if (!options.config.empty()) {
    auto acquired = AcquireDomain(options.domain_id, options.config);
    if (!acquired.ok()) return acquired.status();
    domain = std::move(acquired).value();
  }
  const dds_entity_t p = dds_create_participant(options.domain_id, nullptr, nullptr);
  if (p < 0) {
    return FromRetcode(p, "dds_create_participant(domain " + std::to_string(options.domain_id) +
                              ")");
  }
  spdlog::debug("dds: participant on domain {} ({})", options.domain_id,
                options.config.empty() ? "CYCLONEDDS_URI/defaults" : "explicit config");
  return Participant(std::move(domain), Entity(p), options.domain_id);
}

Expected<Publisher> Participant::CreatePublisher(const std::vector<std::string>& partitions) const& {
  auto e = CreateWithPartitions(handle(), true, partitions);
  if (!e.ok()) return e.status();
  return Publisher(std::move(e).value());
}

Expected<Subscriber> Participant::CreateSubscriber(
    const std::vector<std::string>& partitions) const& {
  auto e = CreateWithPartitions(handle(), false, partitions);
  if (!e.ok()) return e.status();
  return Subscriber(std::move(e).value());
}

}  // namespace dptune::dds
