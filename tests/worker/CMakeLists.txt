add_subdirectory(sim)
dptune_add_test(worker_episode_pool_test SOURCES episode_pool_test.cpp LIBS dptune::episode
  LABELS unit threads)
dptune_add_test(worker_units_test SOURCES units_test.cpp LIBS dptune::episode)
dptune_add_test(worker_constraints_test SOURCES constraints_test.cpp LIBS dptune::episode GTest::gmock)
dptune_add_test(worker_episode_summary_test SOURCES episode_summary_test.cpp LIBS dptune::episode)
