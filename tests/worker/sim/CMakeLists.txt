dptune_add_test(sim_controller_test SOURCES controller_test.cpp LIBS dptune::sim)
dptune_add_test(sim_integrators_test SOURCES integrators_test.cpp LIBS dptune::sim)
dptune_add_test(sim_metrics_test SOURCES metrics_test.cpp LIBS dptune::sim)
dptune_add_test(sim_episode_test SOURCES episode_test.cpp LIBS dptune::sim)
dptune_add_test(sim_sea_state_test SOURCES sea_state_test.cpp LIBS dptune::sim dptune::config)
target_compile_definitions(sim_sea_state_test PRIVATE DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dptune_add_test(sim_disturbance_table_test SOURCES disturbance_table_test.cpp
  LIBS dptune::sim dptune::config)
target_compile_definitions(sim_disturbance_table_test PRIVATE DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
