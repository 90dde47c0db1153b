foreach(unit local_evaluator cmaes median stop_criteria search_space job_config durable_file
    results_writer checkpoint_store robot_validation trace_store restart_rule
    final_selection sweep)
  ramone_test(${unit}_test SOURCES ${unit}_test.cc
              LIBRARIES ramone_coordinator_eval ramone_sweep ramone_worker_analytic ramone_control)
endforeach()
# results_writer_test reads the committed co-design run (docs/codesign/).
target_compile_definitions(results_writer_test PRIVATE RAMONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

ramone_test(coordinator_main_test SOURCES coordinator_main_test.cc LIBRARIES ramone_proto
            NEEDS RAMONE_COORDINATOR_BIN=ramone-coordinator)
ramone_test(backend_factory_test SOURCES backend_factory_test.cc
            LIBRARIES ramone_coordinator_backends ramone_gaits)

# The DDS evaluator against in-process workers and fakes.
ramone_test(dds_evaluator_test SOURCES dds_evaluator_test.cc
            LIBRARIES ramone_coordinator_dds ramone_worker_service ramone_worker_analytic
            DDS_DOMAIN TIMEOUT 120)
ramone_test_costs(coordinator.dds_evaluator_test 13)

# Spawning real ramone-worker processes.
ramone_test(worker_spawner_test SOURCES worker_spawner_test.cc LIBRARIES ramone_coordinator_dds
            NEEDS RAMONE_WORKER_BINARY=ramone-worker DDS_DOMAIN TIMEOUT 60)

# Worker id -> participant bindings, the worker table and the scheduler (no DDS traffic).
foreach(unit worker_binding worker_table scheduler)
  ramone_test(${unit}_test SOURCES ${unit}_test.cc LIBRARIES ramone_coordinator_dds)
endforeach()

# A gait design job and the library writer, as a user runs them.
ramone_test(gait_library_main_test SOURCES gait_library_main_test.cc LIBRARIES ramone_gaits
            NEEDS RAMONE_COORDINATOR_BIN=ramone-coordinator
                  RAMONE_GAIT_LIBRARY_BIN=ramone-gait-library DDS_DOMAIN)
