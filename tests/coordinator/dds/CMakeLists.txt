# The pure decisions of the distributed path (coordinator/dds), driven by a fake clock.
dptune_add_test(scheduling_task_scheduler_test SOURCES task_scheduler_test.cpp
  LIBS dptune::scheduling GTest::gmock)
dptune_add_test(scheduling_worker_registry_test SOURCES worker_registry_test.cpp
  LIBS dptune::scheduling GTest::gmock)
dptune_add_test(scheduling_run_claim_test SOURCES run_claim_test.cpp
  LIBS dptune::scheduling GTest::gmock)
