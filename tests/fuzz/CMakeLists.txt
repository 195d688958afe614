# The fuzz cases (cases.cpp) are plain functions: replay_test.cpp runs every kept input through
# them in the ordinary test build; the libFuzzer targets (clang only: DPTUNE_FUZZ=ON, as the
# sanitizer build of scripts/sanitize address,undefined configures it) drive them with libFuzzer.
# scripts/fuzz replays each target's corpus (tests/fuzz/corpus/<name>/), then fuzzes it for a
# bounded time.
add_library(dptune_fuzz_cases STATIC cases.cpp)
target_include_directories(dptune_fuzz_cases PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_fuzz_cases PUBLIC dptune::coordinator dptune::scheduling
  PRIVATE dptune_warnings)

if(DPTUNE_BUILD_TESTS)
  dptune_add_test(fuzz_replay_test SOURCES replay_test.cpp LIBS dptune_fuzz_cases)
  target_compile_definitions(fuzz_replay_test PRIVATE DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

function(dptune_fuzz_target name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE dptune_fuzz_cases dptune_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

if(DPTUNE_FUZZ)
  dptune_fuzz_target(config_fuzz config_fuzz.cpp)
  dptune_fuzz_target(sample_fuzz sample_fuzz.cpp)
  dptune_fuzz_target(worker_status_fuzz worker_status_fuzz.cpp)
  dptune_fuzz_target(task_fuzz task_fuzz.cpp)
  dptune_fuzz_target(checkpoint_fuzz checkpoint_fuzz.cpp)
endif()
