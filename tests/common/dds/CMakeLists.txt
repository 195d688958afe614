dptune_add_test(dds_adapter_test SOURCES adapter_test.cpp LIBS dptune::dds LABELS unit dds threads)
target_compile_definitions(dds_adapter_test PRIVATE DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_subdirectory(messages)
