# tests/control: controller, gaits, cost and episodes (physics tests use the sim).
foreach(unit bezier episode_params fall_reason episode_log score drive_electrics hzd_controller gait_design gait_library episode
    mock_robot robot_interface sim_robot standing_start disturbance)
  add_executable(${unit}_test ${unit}_test.cc)
  target_link_libraries(${unit}_test PRIVATE ramone_gaits GTest::gtest_main)
  ramone_warnings(${unit}_test)
  gtest_discover_tests(${unit}_test TEST_PREFIX control. DISCOVERY_TIMEOUT 60)
endforeach()

add_executable(episode_main_test episode_main_test.cc)
target_link_libraries(episode_main_test PRIVATE GTest::gtest_main)
target_compile_definitions(episode_main_test PRIVATE
  RAMONE_EPISODE_BIN="$<TARGET_FILE:ramone-episode>")
add_dependencies(episode_main_test ramone-episode)
ramone_warnings(episode_main_test)
gtest_discover_tests(episode_main_test TEST_PREFIX control. DISCOVERY_TIMEOUT 60)

add_executable(gait_design_main_test gait_design_main_test.cc)
target_link_libraries(gait_design_main_test PRIVATE ramone_control GTest::gtest_main)
target_compile_definitions(gait_design_main_test PRIVATE
  RAMONE_GAIT_DESIGN_BIN="$<TARGET_FILE:ramone-gait-design>")
add_dependencies(gait_design_main_test ramone-gait-design)
ramone_warnings(gait_design_main_test)
gtest_discover_tests(gait_design_main_test TEST_PREFIX control. DISCOVERY_TIMEOUT 60)
