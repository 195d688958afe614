# Ask/tell particle-swarm optimiser (no DDS, no ship): options, swarm, checkpoint conversion.
add_library(dptune_pso STATIC options.cpp swarm.cpp swarm_state_proto.cpp pareto.cpp
  state_checks.cpp islands.cpp)
target_include_directories(dptune_pso PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(dptune_pso PUBLIC cxx_std_20)
target_link_libraries(dptune_pso
  PUBLIC dptune_pso_proto dptune::common
  PRIVATE dptune_warnings)
add_library(dptune::pso ALIAS dptune_pso)
dptune_fuzz_instrument(dptune_pso)  # checkpoint_fuzz (state checks, restore)
