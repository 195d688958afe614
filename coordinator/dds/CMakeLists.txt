# The decisions of the distributed path, without DDS or a clock: which worker is ready
# (WorkerRegistry) and which job goes where, when it is re-issued and which answer wins
# (TaskScheduler), whether a run id is free to claim (run_claim). Unit-tested with a fake clock
# in tests/coordinator/dds.
add_library(dptune_scheduling STATIC worker_registry.cpp task_scheduler.cpp run_claim.cpp)
target_include_directories(dptune_scheduling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_scheduling
  PUBLIC dptune::dds_messages dptune::episode
  PRIVATE dptune_warnings)
add_library(dptune::scheduling ALIAS dptune_scheduling)
dptune_fuzz_instrument(dptune_scheduling)  # sample_fuzz
