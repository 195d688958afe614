# The distributed service over DDS: real coordinator/worker processes on loopback (label dds).
dptune_add_test(dds_service_test SOURCES service_test.cpp ../app/cli_runner.cpp
  LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS dds)
target_compile_definitions(dds_service_test PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_service_test dptune)

dptune_add_test(dds_scenarios_test SOURCES scenarios_test.cpp ../app/cli_runner.cpp
  LIBS nlohmann_json::nlohmann_json LABELS dds)
target_compile_definitions(dds_scenarios_test PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_scenarios_test dptune)

# Coordinator crash (kill -9), SIGINT/SIGTERM and --resume; refused checkpoints (label dds).
dptune_add_test(dds_resume_test SOURCES resume_test.cpp ../app/cli_runner.cpp
  LIBS dptune::dds_messages dptune::coordinator nlohmann_json::nlohmann_json LABELS dds)
target_compile_definitions(dds_resume_test PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_resume_test dptune)

# Chaos: random kill -9 of workers every 1-2 s and one kill -9 + resume of the coordinator.
dptune_add_test(dds_chaos_test SOURCES chaos_test.cpp ../app/cli_runner.cpp
  LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS dds)
target_compile_definitions(dds_chaos_test PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_chaos_test dptune)

# The session handshake: no task to a worker that has not confirmed the coordinator's session.
dptune_add_test(dds_handshake_test SOURCES handshake_test.cpp ../app/cli_runner.cpp
  LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS dds)
target_compile_definitions(dds_handshake_test PRIVATE DPTUNE_BIN="$<TARGET_FILE:dptune>"
  DPTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_handshake_test dptune)
