# What the tests share (linked into every test program; a static library, so a program takes only
# what it uses): running `dptune` and other programs as a user would, the result files read back,
# the bit-for-bit comparison of two runs (process.hpp, cli_runner.hpp). The header-only helpers
# beside them (must.hpp, temp_dir.hpp, skip.hpp, sanitized.hpp, config_text.hpp) need nothing.
add_library(dptune_test_support STATIC cli_runner.cpp process.cpp)
target_include_directories(dptune_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune_test_support PUBLIC GTest::gtest nlohmann_json::nlohmann_json
  PRIVATE dptune_warnings)
# The path only: the programs that start dptune depend on it themselves (RUNS_DPTUNE), so the unit
# tests do not wait for the executable to build.
target_compile_definitions(dptune_test_support PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>")

