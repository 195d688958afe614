# Label `threads`: in-process thread-pool tests, run under ThreadSanitizer (scripts/sanitize).
dptune_add_test(coordinator_tuning_run_test SOURCES tuning_run_test.cpp
  LIBS dptune::coordinator GTest::gmock LABELS unit threads)
dptune_add_test(coordinator_caching_evaluator_test SOURCES caching_evaluator_test.cpp
  LIBS dptune::coordinator)
dptune_add_test(coordinator_scenarios_test SOURCES scenarios_test.cpp
  LIBS dptune::coordinator GTest::gmock)
dptune_add_test(coordinator_pareto_run_test SOURCES pareto_run_test.cpp
  LIBS dptune::coordinator nlohmann_json::nlohmann_json GTest::gmock)
if(DPTUNE_WITH_DDS)
  # Validation of received Result samples, one test per drop reason; replays the kept fuzz inputs.
  dptune_add_test(coordinator_result_validation_test SOURCES result_validation_test.cpp
    LIBS dptune::dds_coordinator)
  target_compile_definitions(coordinator_result_validation_test PRIVATE
    DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
