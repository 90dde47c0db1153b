foreach(unit local_evaluator rng cmaes stop_criteria search_space job_config sweep)
  add_executable(${unit}_test ${unit}_test.cc)
  target_link_libraries(${unit}_test PRIVATE ramone_coordinator_eval ramone_cmaes
                        ramone_worker_analytic GTest::gtest_main)
  ramone_warnings(${unit}_test)
  gtest_discover_tests(${unit}_test)
endforeach()

add_executable(coordinator_main_test coordinator_main_test.cc)
target_link_libraries(coordinator_main_test PRIVATE GTest::gtest_main)
target_compile_definitions(coordinator_main_test PRIVATE
                           RAMONE_COORDINATOR_BIN="$<TARGET_FILE:ramone-coordinator>")
add_dependencies(coordinator_main_test ramone-coordinator)
ramone_warnings(coordinator_main_test)
gtest_discover_tests(coordinator_main_test)

add_executable(backend_factory_test backend_factory_test.cc)
target_link_libraries(backend_factory_test PRIVATE ramone_coordinator_backends GTest::gtest_main)
ramone_warnings(backend_factory_test)
gtest_discover_tests(backend_factory_test)
