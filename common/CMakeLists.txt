# Shared by coordinator and worker: status, logging, config loading/validation.

# configs/paper.textproto is embedded so that `dptune` without -c runs the paper's set-up.
file(READ ${PROJECT_SOURCE_DIR}/configs/paper.textproto DPTUNE_PAPER_CONFIG)
configure_file(paper_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/paper_config.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/configs/paper.textproto)

add_library(dptune_common STATIC logging.cpp config.cpp files.cpp process.cpp ${CMAKE_CURRENT_BINARY_DIR}/paper_config.cpp)
target_include_directories(dptune_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_common
  PUBLIC dptune::proto dptune::sim spdlog::spdlog Threads::Threads
  PRIVATE dptune_warnings)
add_library(dptune::common ALIAS dptune_common)
dptune_fuzz_instrument(dptune_common)  # config_fuzz

# The Cyclone DDS adapters (RAII handles, QoS, Status conversion) live in common/dds.
if(DPTUNE_WITH_DDS)
  add_subdirectory(dds)
endif()
