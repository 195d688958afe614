# The dptune command run as a user would: a real process, real files.
dptune_add_test(app_simulate_test SOURCES simulate_test.cpp
  LIBS nlohmann_json::nlohmann_json GTest::gmock LABELS cli RUNS_DPTUNE)

dptune_add_test(app_run_test SOURCES run_test.cpp
  LIBS nlohmann_json::nlohmann_json GTest::gmock LABELS cli RUNS_DPTUNE)

dptune_add_test(app_bad_input_test SOURCES bad_input_test.cpp
  LIBS GTest::gmock LABELS cli RUNS_DPTUNE)

dptune_add_test(app_evaluate_test SOURCES evaluate_test.cpp
  LIBS nlohmann_json::nlohmann_json GTest::gmock LABELS cli RUNS_DPTUNE)
