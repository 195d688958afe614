# The `dptune` command: thin subcommand front ends over the libraries.
add_executable(dptune main.cpp common.cpp simulate_command.cpp evaluate_command.cpp
  run_command.cpp run_common.cpp report_command.cpp version.cpp)
# `dptune --version` names the commit it was built from: git_version.h, written at every build
# (only when the commit or its dirty flag changed).
add_custom_target(dptune_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/git_version.h
    -P ${CMAKE_CURRENT_SOURCE_DIR}/git_version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/git_version.h
  COMMENT "git commit for dptune --version")
add_dependencies(dptune dptune_git_version)
target_include_directories(dptune PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(dptune PRIVATE DPTUNE_VERSION="${PROJECT_VERSION}")
if(DPTUNE_WITH_DDS)
  target_sources(dptune PRIVATE coordinator_command.cpp worker_command.cpp best_command.cpp
    status_command.cpp dds_run.cpp)
  target_link_libraries(dptune PRIVATE dptune::dds_coordinator dptune::worker_node
    nlohmann_json::nlohmann_json)
  target_compile_definitions(dptune PRIVATE DPTUNE_WITH_DDS)
else()
  target_sources(dptune PRIVATE dds_stub.cpp)
endif()
target_link_libraries(dptune PRIVATE dptune::coordinator dptune::episode dptune::config
  CLI11::CLI11 dptune_warnings)
target_include_directories(dptune PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(dptune PRIVATE dptune::report)
# The subcommands share heavy headers (CLI11, spdlog, nlohmann-json, the generated protobuf and
# DDS types): compiled as two unity batches they build in about half the time, which matters most
# for the sanitizer builds of CI (docs/ci.md). version.cpp stays apart: git_version.h changes with
# every commit.
set_target_properties(dptune PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
set_source_files_properties(version.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
