# Shared by every part of dptune: status, logging, checks, files and processes. It includes
# nothing of the rest (the config layer is config/).

add_library(dptune_common STATIC logging.cpp files.cpp process.cpp field_error.cpp)
target_include_directories(dptune_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_common
  PUBLIC spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE dptune_warnings)
add_library(dptune::common ALIAS dptune_common)

# The Cyclone DDS adapters (RAII handles, QoS, Status conversion) live in common/dds.
if(DPTUNE_WITH_DDS)
  add_subdirectory(dds)
endif()
