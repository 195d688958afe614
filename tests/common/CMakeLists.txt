dptune_add_test(common_files_test SOURCES files_test.cpp LIBS dptune::common LABELS unit threads)
dptune_add_test(common_logging_test SOURCES logging_test.cpp LIBS dptune::common)
dptune_add_test(common_field_error_test SOURCES field_error_test.cpp LIBS dptune::common)
