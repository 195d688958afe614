cmake_minimum_required(VERSION 3.19)
project(dptune VERSION 0.1.0 LANGUAGES C CXX)

option(DPTUNE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DPTUNE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DPTUNE_WERROR "Treat warnings as errors (CI)" OFF)
option(DPTUNE_WITH_DDS "Build the Cyclone DDS transport" ON)
option(DPTUNE_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(DPTUNE_BUILD_PYTHON "Build the Python module (build/python/dptune, needs pybind11-dev)" ON)
set(DPTUNE_SANITIZE "" CACHE STRING
  "Sanitizers for the whole build, e.g. address,undefined or thread (empty: none)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings for our own C++ only (generated C from idlc is compiled without them).
add_library(dptune_warnings INTERFACE)
target_compile_options(dptune_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>
  $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<BOOL:${DPTUNE_WERROR}>>:-Werror>
  # GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O2
  # (GCC bug 105651); they are not about our code.
  $<$<AND:$<COMPILE_LANGUAGE:CXX>,$<CXX_COMPILER_ID:GNU>>:-Wno-restrict>)

# The Python module links the static libraries into a shared object: they are built as
# position-independent code. -fno-semantic-interposition keeps GCC inlining and calling our own
# functions directly as it does for the executables' -fPIE (docs/benchmarks.md: the same
# instruction count per episode).
if(DPTUNE_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fno-semantic-interposition>)
  endif()
endif()

if(DPTUNE_SANITIZE)
  add_compile_options(-fsanitize=${DPTUNE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DPTUNE_SANITIZE})
  # Tests that scale their work to the build (clang, unlike g++, defines no __SANITIZE_*__).
  add_compile_definitions(DPTUNE_SANITIZED=1)
endif()
if(DPTUNE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DPTUNE_FUZZ=ON needs clang (CC=clang CXX=clang++): libFuzzer is clang's")
endif()
# With DPTUNE_FUZZ, the libraries a fuzz target drives get libFuzzer's coverage instrumentation,
# so that it sees the branches of the decoders and validators, not only those of the target's own
# file. Only those: in the simulator's hot loop the comparison hooks would slow the sanitized test
# programs of the same build (scripts/sanitize address,undefined builds both) several times.
function(dptune_fuzz_instrument target)
  if(DPTUNE_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
if(DPTUNE_WITH_DDS)
  find_package(CycloneDDS 0.10 REQUIRED CONFIG)
endif()

if(DPTUNE_BUILD_PYTHON)
  # Debian's python3 (where python3-scipy and python3-pytest are), not one found first on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 REQUIRED CONFIG)
endif()
if(DPTUNE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(worker)
add_subdirectory(config)
add_subdirectory(coordinator)
add_subdirectory(report)
add_subdirectory(app)
if(DPTUNE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(DPTUNE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DPTUNE_FUZZ AND NOT DPTUNE_BUILD_TESTS AND DPTUNE_WITH_DDS)
  add_subdirectory(tests/fuzz)  # with the tests, tests/CMakeLists.txt adds it
endif()
if(DPTUNE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
