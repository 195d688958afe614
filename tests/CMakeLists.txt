# One *_test.cpp per unit, mirroring the source folders.
#
# Labels (ctest -L; docs/ci.md says which CI step runs which):
#   unit      in-process tests (the default): no child process, no network beyond loopback
#             participants of the test's own
#   cli       the dptune binary run as a user would (real processes and files, no DDS run)
#   dds       real coordinator/worker processes over DDS on loopback
#   threads   in-process tests of the thread pools (also unit; ThreadSanitizer runs them)
#   security, netns, docker, containers, browser, peers: see tests/cluster, tests/report,
#             tests/peers
#
# Every test program is recorded with its labels in ${CMAKE_BINARY_DIR}/test_programs.txt
# ("<target> <label;label>" per line): scripts/sanitize builds only the programs of the labels it
# runs.
set(DPTUNE_TEST_PROGRAMS_FILE ${CMAKE_BINARY_DIR}/test_programs.txt)
file(WRITE ${DPTUNE_TEST_PROGRAMS_FILE} "")

# gtest_discover_tests applies only the first element of a LABELS list; a ctest include file run
# after discovery sets the whole list on each discovered test of the program.
set(DPTUNE_TEST_LABELS_FILE ${CMAKE_BINARY_DIR}/test_labels.cmake)
file(WRITE ${DPTUNE_TEST_LABELS_FILE} "")

# dptune_add_test(name SOURCES ... [LIBS ...] [LABELS ...] [RUNS_DPTUNE]): RUNS_DPTUNE for the
# programs that start the dptune binary (DPTUNE_BIN, DPTUNE_SOURCE_DIR, built after it).
function(dptune_add_test name)
  cmake_parse_arguments(ARG "RUNS_DPTUNE" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} dptune_test_support dptune_test_pch_deps
    GTest::gtest_main dptune_warnings)
  target_precompile_headers(${name} REUSE_FROM dptune_test_pch)
  # GCC 12 at -O3 reports -Warray-bounds / -Wstringop-overflow inside libstdc++'s std::string
  # copies that cannot happen (GCC bug 105329); with the precompiled header its inlining reaches
  # them in a few test bodies. Tests only: the product's code keeps both warnings.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${name} PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  if(ARG_RUNS_DPTUNE)
    target_compile_definitions(${name} PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
      DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} dptune)
  endif()
  list(GET ARG_LABELS 0 first_label)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${first_label})
  file(APPEND ${DPTUNE_TEST_PROGRAMS_FILE} "${name} ${ARG_LABELS}\n")
  list(LENGTH ARG_LABELS label_count)
  if(label_count GREATER 1)
    file(APPEND ${DPTUNE_TEST_LABELS_FILE}
      "foreach(t IN LISTS ${name}_TESTS)\n"
      "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"${ARG_LABELS}\")\n"
      "endforeach()\n")
    # The include file must run in the directory whose tests it labels, after their discovery.
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${DPTUNE_TEST_LABELS_FILE})
  endif()
endfunction()

add_subdirectory(support)
add_subdirectory(worker)
add_subdirectory(common)
add_subdirectory(config)
add_subdirectory(coordinator/pso)
if(DPTUNE_WITH_DDS)
  add_subdirectory(common/dds)
endif()
add_subdirectory(app)
add_subdirectory(coordinator)
add_subdirectory(peers)
if(DPTUNE_WITH_DDS)
  add_subdirectory(dds)
endif()
add_subdirectory(report)
if(DPTUNE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(DPTUNE_WITH_DDS)
  add_subdirectory(cluster)
  add_subdirectory(fuzz)
endif()
