# The protocol layer: one codec per topic (plain struct, Encode, validating Decode) and typed
# endpoints over the RAII adapters of common/dds. The only sources that include the
# idlc-generated headers.
add_library(dptune_dds_messages STATIC
  wire.cpp limits.cpp task.cpp result.cpp worker_status.cpp run_spec.cpp run_status.cpp legacy.cpp)
target_include_directories(dptune_dds_messages PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_dds_messages
  PUBLIC dptune::dds
  PRIVATE dptune_warnings)
add_library(dptune::dds_messages ALIAS dptune_dds_messages)
dptune_fuzz_instrument(dptune_dds_messages)  # sample_fuzz, worker_status_fuzz, task_fuzz
