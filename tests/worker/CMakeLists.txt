add_executable(analytic_backend_test analytic_backend_test.cc)
target_link_libraries(analytic_backend_test PRIVATE ramone_worker_analytic GTest::gtest_main)
ramone_warnings(analytic_backend_test)
gtest_discover_tests(analytic_backend_test)

add_executable(sim_backend_test sim_backend_test.cc)
target_link_libraries(sim_backend_test PRIVATE ramone_worker_sim GTest::gtest_main)
ramone_warnings(sim_backend_test)
gtest_discover_tests(sim_backend_test)

# The worker's side of the wire, against a fake coordinator in the same process.
add_executable(worker_service_test worker_service_test.cc)
target_link_libraries(worker_service_test PRIVATE ramone_worker_service ramone_worker_analytic
                                                  GTest::gtest_main)
ramone_warnings(worker_service_test)
add_test(NAME worker.worker_service_test COMMAND worker_service_test)
set_tests_properties(worker.worker_service_test PROPERTIES
  ENVIRONMENT "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI};RAMONE_TEST_DOMAIN=15" TIMEOUT 60)

# The robot backend against the emulator (loopback, real time, short episodes).
add_executable(robot_backend_test robot_backend_test.cc)
target_link_libraries(robot_backend_test PRIVATE ramone_worker_robot ramone_gaits GTest::gtest_main)
ramone_warnings(robot_backend_test)
gtest_discover_tests(robot_backend_test TEST_PREFIX worker. DISCOVERY_TIMEOUT 60)
add_subdirectory(robot)
