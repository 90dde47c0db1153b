add_executable(local_evaluator_test local_evaluator_test.cc)
target_link_libraries(local_evaluator_test PRIVATE ramone_coordinator_eval ramone_worker_analytic
                      GTest::gtest_main)
ramone_warnings(local_evaluator_test)
gtest_discover_tests(local_evaluator_test)
