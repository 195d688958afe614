# The config layer: a text-format config parsed and validated (every message names its field)
# and turned into what the run and the episode take (RunSetup, Scoring, EpisodeSpec: no protobuf
# type past it). Above the physics and the optimiser, below the run: config -> pso, sim -> common.

# configs/paper.textproto is embedded so that `dptune` without -c runs the paper's set-up.
file(READ ${PROJECT_SOURCE_DIR}/configs/paper.textproto DPTUNE_PAPER_CONFIG)
configure_file(paper_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/paper_config.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/configs/paper.textproto)

add_library(dptune_config STATIC config.cpp objective.cpp run_setup.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/paper_config.cpp)
target_include_directories(dptune_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_config
  PUBLIC dptune::proto dptune::pso dptune::sim dptune::common
  PRIVATE dptune_warnings)
add_library(dptune::config ALIAS dptune_config)
dptune_fuzz_instrument(dptune_config)  # config_fuzz
