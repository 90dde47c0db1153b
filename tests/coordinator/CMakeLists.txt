foreach(unit local_evaluator rng cmaes stop_criteria search_space job_config durable_file scenario
             robot_validation sweep)
  add_executable(${unit}_test ${unit}_test.cc)
  target_link_libraries(${unit}_test PRIVATE ramone_coordinator_eval ramone_cmaes
                        ramone_worker_analytic GTest::gtest_main)
  ramone_warnings(${unit}_test)
  gtest_discover_tests(${unit}_test)
endforeach()

add_executable(coordinator_main_test coordinator_main_test.cc)
target_link_libraries(coordinator_main_test PRIVATE ramone_proto GTest::gtest_main)
target_compile_definitions(coordinator_main_test PRIVATE
                           RAMONE_COORDINATOR_BIN="$<TARGET_FILE:ramone-coordinator>")
add_dependencies(coordinator_main_test ramone-coordinator)
ramone_warnings(coordinator_main_test)
gtest_discover_tests(coordinator_main_test)

add_executable(backend_factory_test backend_factory_test.cc)
target_link_libraries(backend_factory_test PRIVATE ramone_coordinator_backends GTest::gtest_main)
ramone_warnings(backend_factory_test)
gtest_discover_tests(backend_factory_test)

# The DDS evaluator against in-process workers and fakes (domain 16).
add_executable(dds_evaluator_test dds_evaluator_test.cc)
target_link_libraries(dds_evaluator_test PRIVATE ramone_coordinator_dds ramone_worker_service
                                                 ramone_worker_analytic GTest::gtest_main)
ramone_warnings(dds_evaluator_test)
add_test(NAME coordinator.dds_evaluator_test COMMAND dds_evaluator_test)
set_tests_properties(coordinator.dds_evaluator_test PROPERTIES
  ENVIRONMENT "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI};RAMONE_TEST_DOMAIN=16" TIMEOUT 120)

# Spawning real ramone-worker processes (domain 17).
add_executable(worker_spawner_test worker_spawner_test.cc)
target_link_libraries(worker_spawner_test PRIVATE ramone_coordinator_dds GTest::gtest_main)
target_compile_definitions(worker_spawner_test PRIVATE
  RAMONE_WORKER_BINARY="$<TARGET_FILE:ramone-worker>")
add_dependencies(worker_spawner_test ramone-worker)
ramone_warnings(worker_spawner_test)
add_test(NAME coordinator.worker_spawner_test COMMAND worker_spawner_test)
set_tests_properties(coordinator.worker_spawner_test PROPERTIES
  ENVIRONMENT "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI};RAMONE_TEST_DOMAIN=17" TIMEOUT 60)

# Worker id -> participant bindings (no DDS).
add_executable(worker_binding_test worker_binding_test.cc)
target_link_libraries(worker_binding_test PRIVATE ramone_coordinator_dds GTest::gtest_main)
ramone_warnings(worker_binding_test)
gtest_discover_tests(worker_binding_test)
