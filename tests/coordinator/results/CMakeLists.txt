dptune_add_test(coordinator_results_best_record_test SOURCES best_record_test.cpp
  LIBS dptune::results GTest::gmock)
dptune_add_test(coordinator_results_evaluations_csv_test SOURCES evaluations_csv_test.cpp
  LIBS dptune::results GTest::gmock)
dptune_add_test(coordinator_results_pareto_csv_test SOURCES pareto_csv_test.cpp
  LIBS dptune::results GTest::gmock)
# checkpoint.textproto's seal and text (the test kept its name from before it moved into results/).
dptune_add_test(coordinator_checkpoint_file_test SOURCES checkpoint_file_test.cpp
  LIBS dptune::results GTest::gmock)
# The results directory: fresh start, iterations in order with their digests, resume's cut and
# refusals, the writer lock.
dptune_add_test(coordinator_results_dir_test SOURCES results_dir_test.cpp
  LIBS dptune::results GTest::gmock)
dptune_add_test(coordinator_results_history_csv_test SOURCES history_csv_test.cpp
  LIBS dptune::results)
