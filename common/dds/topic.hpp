#pragma once
/// Typed topics over idlc-generated C types (T needs a dds::TopicTraits<T> where a Topic<T> is
/// created; elsewhere T may be an incomplete type).

#include <string>

#include <dds/dds.h>

#include "common/dds/entity.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/retcode.hpp"
#include "common/status.hpp"

namespace dptune::dds {

/// Maps a generated C type to its descriptor (Descriptor()) and default topic name (kName).
/// Specialised for dptune's types in common/dds/messages/traits.hpp; specialise it for any other
/// idlc type to use Topic/Writer/Reader with it.
template <typename T>
struct TopicTraits;

/// Move-only topic handle. Topic QoS is left at defaults: readers and writers carry their own.
template <typename T>
class Topic {
 public:
  /// name: empty for TopicTraits<T>::kName (tests pass unique names).
  static Expected<Topic> Create(const Participant& participant, const std::string& name = "") {
    const std::string n = name.empty() ? std::string(TopicTraits<T>::kName) : name;
    const dds_entity_t t =
        dds_create_topic(participant.handle(), TopicTraits<T>::Descriptor(), n.c_str(), nullptr,
                         nullptr);
    if (t < 0) return FromRetcode(t, "dds_create_topic(" + n + ")");
    return Topic(Entity(t), n);
  }
  static Expected<Topic> Create(Participant&&, const std::string& = "") = delete;

  dds_entity_t handle() const { return entity_.handle(); }
  const std::string& name() const { return name_; }

 private:
  Topic(Entity e, std::string name) : entity_(std::move(e)), name_(std::move(name)) {}
  Entity entity_;
  std::string name_;
};

}  // namespace dptune::dds
