# tests/worker/robot: the protocol, the emulator, the UDP link, pacing and the safety supervisor.
# Loopback only (127.0.0.1); real-time tests are short.
foreach(unit protocol emulator udp_robot paced_robot supervisor trial_limiter trial_trace
    operator_console)
  add_executable(${unit}_test ${unit}_test.cc)
  target_link_libraries(${unit}_test PRIVATE ramone_robot ramone_gaits GTest::gtest_main)
  ramone_warnings(${unit}_test)
  gtest_discover_tests(${unit}_test TEST_PREFIX worker.robot. DISCOVERY_TIMEOUT 60)
endforeach()
