# PSO tests (see coordinator/pso)
dptune_add_test(pso_swarm_test SOURCES swarm_test.cpp LIBS dptune::pso GTest::gmock)
dptune_add_test(pso_options_test SOURCES options_test.cpp LIBS dptune::pso GTest::gmock)
dptune_add_test(pso_swarm_state_proto_test SOURCES swarm_state_proto_test.cpp
  LIBS dptune::pso GTest::gmock)
dptune_add_test(pso_pareto_test SOURCES pareto_test.cpp LIBS dptune::pso)
dptune_add_test(pso_mopso_state_test SOURCES mopso_state_test.cpp LIBS dptune::pso GTest::gmock)
dptune_add_test(pso_islands_test SOURCES islands_test.cpp LIBS dptune::pso GTest::gmock)
