add_subdirectory(pso)
add_subdirectory(results)

# The tuning run: evaluators (in-process, cache), the run loop, checkpoints, results, the live
# progress line.
add_library(dptune_coordinator STATIC
  objectives.cpp scoring.cpp local_evaluator.cpp caching_evaluator.cpp
  run_optimizer.cpp tuning_run.cpp gain_sets.cpp progress.cpp)
target_include_directories(dptune_coordinator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_coordinator
  PUBLIC dptune::pso dptune::episode dptune::config dptune::results dptune::checkpoint_proto
    Threads::Threads
  PRIVATE dptune_warnings)
add_library(dptune::coordinator ALIAS dptune_coordinator)
dptune_fuzz_instrument(dptune_coordinator)  # config_fuzz (run set-up), checkpoint_fuzz (loader)

# The DDS side of the coordinator: DdsEvaluator (tasks to workers, re-issue, validation) and the
# RunStatus publisher.
if(DPTUNE_WITH_DDS)
  add_subdirectory(dds)
  add_library(dptune_dds_coordinator STATIC dds_evaluator.cpp run_status_publisher.cpp)
  target_include_directories(dptune_dds_coordinator PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(dptune_dds_coordinator
    PUBLIC dptune::coordinator dptune::scheduling dptune::dds_messages
    PRIVATE nlohmann_json::nlohmann_json dptune_warnings)
  add_library(dptune::dds_coordinator ALIAS dptune_dds_coordinator)
endif()
