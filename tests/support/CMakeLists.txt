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

# Every test program compiles with one precompiled header of what nearly all of them parse
# (GoogleTest and GoogleMock, nlohmann-json, Eigen, protobuf's message headers, the standard
# library): parsing it took ~3 s of each test file's ~8 s under clang ASan (docs/ci.md). The host
# is an executable so that its flags (-fPIE) are those of the test programs that reuse it; those
# link dptune_test_pch_deps for the include paths the header needs.
add_library(dptune_test_pch_deps INTERFACE)
target_link_libraries(dptune_test_pch_deps INTERFACE GTest::gmock nlohmann_json::nlohmann_json
  Eigen3::Eigen protobuf::libprotobuf)
add_executable(dptune_test_pch pch_host.cpp)
target_link_libraries(dptune_test_pch PRIVATE dptune_test_pch_deps dptune_warnings)
target_precompile_headers(dptune_test_pch PRIVATE
  <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdlib> <cstring> <filesystem>
  <fstream> <functional> <limits> <map> <memory> <optional> <set> <sstream> <string> <thread>
  <utility> <vector>
  <gtest/gtest.h> <gmock/gmock.h> <nlohmann/json.hpp> <Eigen/Core>
  <google/protobuf/message.h> <google/protobuf/repeated_field.h>
  <google/protobuf/generated_message_reflection.h>)

# Under a sanitizer the test programs' own code is compiled at -O0 (the libraries keep -O2): it is
# set-up and assertions, not the hot loop.
if(DPTUNE_SANITIZE)
  target_compile_options(dptune_test_pch_deps INTERFACE -O0)
endif()
