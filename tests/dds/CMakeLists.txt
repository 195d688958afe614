# The distributed service over DDS: real coordinator/worker processes on loopback (label dds).
dptune_add_test(dds_service_test SOURCES service_test.cpp
  LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS dds RUNS_DPTUNE)

dptune_add_test(dds_scenarios_test SOURCES scenarios_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS dds RUNS_DPTUNE)

# Coordinator crash (kill -9), SIGINT/SIGTERM and --resume; refused checkpoints (label dds).
dptune_add_test(dds_resume_test SOURCES resume_test.cpp
  LIBS dptune::dds_messages dptune::coordinator nlohmann_json::nlohmann_json LABELS dds RUNS_DPTUNE)

# Chaos: random kill -9 of workers every 1-2 s and one kill -9 + resume of the coordinator.
dptune_add_test(dds_chaos_test SOURCES chaos_test.cpp
  LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS dds RUNS_DPTUNE)

# The session handshake: no task to a worker that has not confirmed the coordinator's session.
dptune_add_test(dds_handshake_test SOURCES handshake_test.cpp
  LIBS dptune::dds_messages nlohmann_json::nlohmann_json LABELS dds RUNS_DPTUNE)
