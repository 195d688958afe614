dptune_add_test(config_config_test SOURCES config_test.cpp LIBS dptune::config GTest::gmock)
target_compile_definitions(config_config_test PRIVATE DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
dptune_add_test(config_run_setup_test SOURCES run_setup_test.cpp LIBS dptune::config GTest::gmock)
