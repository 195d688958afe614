# Cyclone DDS adapters: RAII entities, typed topics/readers/writers, QoS profiles, config XML,
# and the conversion of dds_return_t codes into Status.
add_library(dptune_dds STATIC
  config.cpp
  entity.cpp
  participant.cpp
  qos.cpp
  retcode.cpp
  waitset.cpp
  writer.cpp)
target_include_directories(dptune_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(dptune_dds PUBLIC cxx_std_20)
target_link_libraries(dptune_dds
  PUBLIC dptune::dds_types dptune::common spdlog::spdlog
  PRIVATE dptune_warnings)
add_library(dptune::dds ALIAS dptune_dds)

add_subdirectory(messages)
