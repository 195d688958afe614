# Google Benchmark programs (not run by ctest): see docs/benchmarks.md for the figures.
add_executable(episode_bench episode_bench.cpp)
target_link_libraries(episode_bench PRIVATE dptune::sim dptune::config benchmark::benchmark
  dptune_warnings)
target_compile_definitions(episode_bench PRIVATE DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(tuning_run_bench tuning_run_bench.cpp)
target_link_libraries(tuning_run_bench PRIVATE dptune::coordinator benchmark::benchmark
  dptune_warnings)

# The optimiser benchmark (docs/benchmarks.md, "Optimiser"). pagmo2 is a bench-only peer: with
# Debian's libpagmo-dev installed it adds pagmo2's PSO and CMA-ES rows; dptune never links it.
add_executable(optimizer_bench optimizer_bench.cpp)
target_link_libraries(optimizer_bench PRIVATE dptune::coordinator CLI11::CLI11 dptune_warnings)
find_package(pagmo CONFIG QUIET)
if(pagmo_FOUND)
  target_link_libraries(optimizer_bench PRIVATE Pagmo::pagmo)
  target_compile_definitions(optimizer_bench PRIVATE DPTUNE_HAVE_PAGMO)
  message(STATUS "optimizer_bench: with pagmo2 ${pagmo_VERSION}")
else()
  message(STATUS "optimizer_bench: without pagmo2 (apt-get install libpagmo-dev to compare)")
endif()
