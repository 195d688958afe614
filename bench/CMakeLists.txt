# Google Benchmark programs (not run by ctest): see docs/benchmarks.md for the figures.
add_executable(episode_bench episode_bench.cpp)
target_link_libraries(episode_bench PRIVATE dptune::sim dptune::common benchmark::benchmark
  dptune_warnings)
target_compile_definitions(episode_bench PRIVATE DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(tuning_run_bench tuning_run_bench.cpp)
target_link_libraries(tuning_run_bench PRIVATE dptune::coordinator benchmark::benchmark
  dptune_warnings)
