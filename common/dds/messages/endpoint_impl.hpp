#pragma once
// The definitions of the MessageWriter / MessageReader / CreateTopic templates, and helpers for
// decoding received samples. Included only by the codec sources of this folder: each defines
// Encode, EncodeKey, Decode and DecodeKey for its message and then instantiates the templates for
// it (DPTUNE_INSTANTIATE_MESSAGE below).

#include <cstring>
#include <span>
#include <type_traits>

#include "common/dds/messages/traits.hpp"
#include "common/dds/messages/wire.hpp"
#include "common/dds/sample.hpp"


namespace dptune::messages {

template <typename M>
Expected<TopicOf<M>> CreateTopic(const dds::Participant& participant, const std::string& name) {
  return TopicOf<M>::Create(participant, name);
}

template <typename M>
Expected<MessageWriter<M>> MessageWriter<M>::Create(const dds::Publisher& publisher,
                                                    const TopicOf<M>& topic, const dds::Qos& qos) {
  auto writer = dds::Writer<WireType>::Create(publisher, topic, qos);
  if (!writer.ok()) return writer.status();
  return MessageWriter(std::move(*writer));
}

template <typename M>
Status MessageWriter<M>::Write(const M& message) const {
  dds::Sample<WireType> sample;
  if (Status s = Encode(message, sample.get()); !s.ok()) return s;
  return writer_.Write(sample.get());
}

template <typename M>
Status MessageWriter<M>::Dispose(const typename M::Key& key) const {
  dds::Sample<WireType> sample;
  if (Status s = EncodeKey(key, sample.get()); !s.ok()) return s;
  return writer_.Dispose(sample.get());
}

template <typename M>
Expected<MessageReader<M>> MessageReader<M>::Create(const dds::Subscriber& subscriber,
                                                    const TopicOf<M>& topic, const dds::Qos& qos) {
  auto reader = dds::Reader<WireType>::Create(subscriber, topic, qos);
  if (!reader.ok()) return reader.status();
  return MessageReader(std::move(*reader));
}

template <typename M>
Expected<size_t> MessageReader<M>::Take(const OnMessage& on_message, const OnInstance& on_instance,
                                        size_t max) const {
  return reader_.Take(
      [&](const WireType& s, const dds::SampleMeta& meta) { on_message(Decode(s), meta); },
      [&](const WireType& key, const dds::SampleMeta& meta) { on_instance(DecodeKey(key), meta); },
      max);
}

template <typename M>
Expected<size_t> MessageReader<M>::Read(const OnMessage& on_message, const OnInstance& on_instance,
                                        size_t max) const {
  return reader_.Read(
      [&](const WireType& s, const dds::SampleMeta& meta) { on_message(Decode(s), meta); },
      [&](const WireType& key, const dds::SampleMeta& meta) { on_instance(DecodeKey(key), meta); },
      max);
}

/// Copies a bounded C string (char[N]) out of a received sample: fails when it has no NUL within
/// its bound (a sample another implementation filled) or, with `required`, when it is empty.
template <size_t N>
Expected<std::string> ReceivedString(const char (&s)[N], const char* field, bool required) {
  size_t n = 0;
  while (n < N && s[n] != '\0') ++n;
  if (n == N) return Malformed(field, "no terminating NUL within its bound of " + std::to_string(N - 1));
  if (required && n == 0) return Malformed(field, "empty");
  return std::string(s, n);
}

/// The elements of a received bounded sequence, in place: fails beyond bound or without a buffer.
/// (In place, not copied: an element may hold an out-of-range enum value, which is read only as
/// its integer, RawEnum below.)
template <typename Seq>
auto ReceivedSpan(const Seq& seq, uint32_t bound, const char* field)
    -> Expected<std::span<const std::remove_pointer_t<decltype(seq._buffer)>>> {
  using Elem = const std::remove_pointer_t<decltype(seq._buffer)>;
  if (seq._length > bound) {
    return Malformed(field, std::to_string(seq._length) + " elements exceed the bound of " +
                                std::to_string(bound));
  }
  if (seq._length > 0 && seq._buffer == nullptr) {
    return Malformed(field, "length " + std::to_string(seq._length) + " without a buffer");
  }
  if (seq._length == 0) return std::span<Elem>();
  return std::span<Elem>(seq._buffer, seq._length);
}

/// The elements of a received bounded sequence: fails beyond bound or without a buffer.
template <typename Seq>
auto ReceivedSequence(const Seq& seq, uint32_t bound, const char* field)
    -> Expected<std::vector<std::remove_cv_t<std::remove_pointer_t<decltype(seq._buffer)>>>> {
  if (seq._length > bound) {
    return Malformed(field, std::to_string(seq._length) + " elements exceed the bound of " +
                                std::to_string(bound));
  }
  if (seq._length > 0 && seq._buffer == nullptr) {
    return Malformed(field, "length " + std::to_string(seq._length) + " without a buffer");
  }
  return std::vector<std::remove_cv_t<std::remove_pointer_t<decltype(seq._buffer)>>>(
      seq._buffer, seq._buffer + seq._length);
}

/// An enum field as the integer it is on the wire (loading an out-of-range value through the enum
/// type would be undefined behaviour, and a sample may carry any value).
template <typename E>
int32_t RawEnum(const E& e) {
  static_assert(sizeof(E) == sizeof(int32_t));
  int32_t raw = 0;
  std::memcpy(&raw, &e, sizeof raw);
  return raw;
}

}  // namespace dptune::messages

#define DPTUNE_INSTANTIATE_MESSAGE(M)                                                            \
  template Expected<TopicOf<M>> CreateTopic<M>(const dds::Participant&, const std::string&);    \
  template class MessageWriter<M>;                                                               \
  template class MessageReader<M>;
