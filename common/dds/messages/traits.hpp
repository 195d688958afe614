#pragma once
// The generated C types and their DDS descriptors and topic names (dds::TopicTraits), for the
// codec sources of this folder and the adapter tests (tests/common/dds), which exercise the
// adapters with the frozen protocol-1 types. Nothing else includes this header.

#include "common/dds/topic.hpp"
#include "dptune.h"
#include "dptune_v1.h"

namespace dptune::dds {

#define DPTUNE_TOPIC_TRAITS(TYPE, NAME)                                         \
  template <>                                                                   \
  struct TopicTraits<TYPE> {                                                    \
    static const dds_topic_descriptor_t* Descriptor() { return &TYPE##_desc; }  \
    static constexpr const char* kName = NAME;                                  \
  };
// Protocol 2: the topic names carry the protocol, so that processes of different protocols
// never match on a data topic.
DPTUNE_TOPIC_TRAITS(dptune_v2_Task, "dptune_v2_Task")
DPTUNE_TOPIC_TRAITS(dptune_v2_Result, "dptune_v2_Result")
DPTUNE_TOPIC_TRAITS(dptune_v2_WorkerStatus, "dptune_v2_WorkerStatus")
DPTUNE_TOPIC_TRAITS(dptune_v2_RunSpec, "dptune_v2_RunSpec")
DPTUNE_TOPIC_TRAITS(dptune_v2_RunStatus, "dptune_v2_RunStatus")
// Protocol 1 (dptune 0.1), as it named its topics.
DPTUNE_TOPIC_TRAITS(dptune_dds_Task, "dptune_Task")
DPTUNE_TOPIC_TRAITS(dptune_dds_Result, "dptune_Result")
DPTUNE_TOPIC_TRAITS(dptune_dds_WorkerStatus, "dptune_WorkerStatus")
DPTUNE_TOPIC_TRAITS(dptune_dds_RunSpec, "dptune_RunSpec")
DPTUNE_TOPIC_TRAITS(dptune_dds_RunStatus, "dptune_RunStatus")
#undef DPTUNE_TOPIC_TRAITS

}  // namespace dptune::dds
