add_executable(local_evaluator_test local_evaluator_test.cc)
target_link_libraries(local_evaluator_test PRIVATE ramone_coordinator_eval ramone_worker_analytic
                      GTest::gtest_main)
ramone_warnings(local_evaluator_test)
gtest_discover_tests(local_evaluator_test)

# The DDS evaluator against in-process workers and fakes (domain 16).
add_executable(dds_evaluator_test dds_evaluator_test.cc)
target_link_libraries(dds_evaluator_test PRIVATE ramone_coordinator_dds ramone_worker_service
                                                 ramone_worker_analytic GTest::gtest_main)
ramone_warnings(dds_evaluator_test)
add_test(NAME coordinator.dds_evaluator_test COMMAND dds_evaluator_test)
set_tests_properties(coordinator.dds_evaluator_test PROPERTIES
  ENVIRONMENT "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI};RAMONE_TEST_DOMAIN=16" TIMEOUT 120)
