# Protobuf schemas: the run configuration and the swarm checkpoint.
add_library(dptune_proto STATIC config.proto)
protobuf_generate(TARGET dptune_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(dptune_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dptune_proto PUBLIC protobuf::libprotobuf)
add_library(dptune::proto ALIAS dptune_proto)

# DDS topic types: dptune.idl (protocol 2) and dptune_v1.idl (protocol 1, read only to recognise
# older peers). idlc's C output does not compile as C++, so it is built once here into a static
# library instead of into every consumer; only common/dds/messages/ includes its headers.
if(DPTUNE_WITH_DDS)
  idlc_generate(TARGET dptune_idl_gen FILES dptune.idl dptune_v1.idl
    WARNINGS no-implicit-extensibility)
  add_library(dptune_dds_types STATIC)
  target_link_libraries(dptune_dds_types
    PRIVATE dptune_idl_gen
    PUBLIC CycloneDDS::ddsc)
  target_include_directories(dptune_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
  add_library(dptune::dds_types ALIAS dptune_dds_types)
endif()

# The swarm checkpoint (coordinator/pso), a library of its own so the optimiser does not depend
# on the run configuration.
add_library(dptune_pso_proto STATIC pso.proto)
protobuf_generate(TARGET dptune_pso_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(dptune_pso_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dptune_pso_proto PUBLIC protobuf::libprotobuf)
add_library(dptune::pso_proto ALIAS dptune_pso_proto)

# Run checkpoints (imports pso.proto).
add_library(dptune_checkpoint_proto STATIC checkpoint.proto)
protobuf_generate(TARGET dptune_checkpoint_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(dptune_checkpoint_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dptune_checkpoint_proto PUBLIC dptune_pso_proto protobuf::libprotobuf)
add_library(dptune::checkpoint_proto ALIAS dptune_checkpoint_proto)
