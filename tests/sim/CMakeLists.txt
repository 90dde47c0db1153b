# sim/ unit and physics tests: one executable per unit, named after it.
foreach(unit actuator contacts electrics kinematics model_params simulation standing state
    trace_writer)
  add_executable(sim_${unit}_test ${unit}_test.cc)
  target_link_libraries(sim_${unit}_test PRIVATE ramone_sim GTest::gtest_main)
  ramone_warnings(sim_${unit}_test)
  gtest_discover_tests(sim_${unit}_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endforeach()
