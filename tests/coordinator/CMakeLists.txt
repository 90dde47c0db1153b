foreach(unit local_evaluator rng cmaes stop_criteria)
  add_executable(${unit}_test ${unit}_test.cc)
  target_link_libraries(${unit}_test PRIVATE ramone_coordinator_eval ramone_cmaes
                        ramone_worker_analytic GTest::gtest_main)
  ramone_warnings(${unit}_test)
  gtest_discover_tests(${unit}_test)
endforeach()
