# Label `threads`: in-process thread-pool tests, run under ThreadSanitizer (scripts/sanitize).
dptune_add_test(coordinator_tuning_run_test SOURCES tuning_run_test.cpp
  LIBS dptune::coordinator GTest::gmock LABELS unit threads)
target_compile_definitions(coordinator_tuning_run_test PRIVATE
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Exact pruning keeps the swarm's path (issue 14): runs with and without it, each variant.
# (Label unit only: it adds no threading of its own, and ThreadSanitizer's list is kept short.)
dptune_add_test(coordinator_pruning_test SOURCES pruning_test.cpp
  LIBS dptune::coordinator nlohmann_json::nlohmann_json LABELS unit)
dptune_add_test(coordinator_caching_evaluator_test SOURCES caching_evaluator_test.cpp
  LIBS dptune::coordinator)
dptune_add_test(coordinator_scoring_test SOURCES scoring_test.cpp LIBS dptune::coordinator)
dptune_add_test(coordinator_local_evaluator_test SOURCES local_evaluator_test.cpp
  LIBS dptune::coordinator)
dptune_add_test(coordinator_scenarios_test SOURCES scenarios_test.cpp
  LIBS dptune::coordinator GTest::gmock)
# Resume against tampered and torn CSVs (issue 12, class 3).
dptune_add_test(coordinator_resume_files_test SOURCES resume_files_test.cpp
  LIBS dptune::coordinator GTest::gmock)
dptune_add_test(coordinator_pareto_run_test SOURCES pareto_run_test.cpp
  LIBS dptune::coordinator nlohmann_json::nlohmann_json GTest::gmock)
if(DPTUNE_WITH_DDS)
  add_subdirectory(dds)
  # RunStatusPublisher on a real loopback participant (its flusher thread: label threads too).
  dptune_add_test(coordinator_run_status_publisher_test SOURCES run_status_publisher_test.cpp
    LIBS dptune::dds_coordinator LABELS dds threads)
endif()
add_subdirectory(results)
dptune_add_test(coordinator_gain_sets_test SOURCES gain_sets_test.cpp LIBS dptune::coordinator)
dptune_add_test(coordinator_progress_test SOURCES progress_test.cpp
  LIBS dptune::coordinator GTest::gmock)
dptune_add_test(coordinator_objectives_test SOURCES objectives_test.cpp LIBS dptune::coordinator)
