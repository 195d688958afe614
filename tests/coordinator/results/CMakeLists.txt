dptune_add_test(coordinator_results_best_record_test SOURCES best_record_test.cpp
  LIBS dptune::results GTest::gmock)
dptune_add_test(coordinator_results_evaluations_csv_test SOURCES evaluations_csv_test.cpp
  LIBS dptune::results GTest::gmock)
dptune_add_test(coordinator_results_pareto_csv_test SOURCES pareto_csv_test.cpp
  LIBS dptune::results GTest::gmock)
