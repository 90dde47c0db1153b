# tests/control: controller, gaits, cost and episodes (physics tests use the sim).
foreach(unit bezier episode_params fall_reason episode_log score drive_electrics gains hzd_controller
    gait_design design_objective codesign gait_library episode mock_robot robot_interface sim_robot
    standing_start start_push disturbance run_directory episode_cli)
  ramone_test(${unit}_test SOURCES ${unit}_test.cc LIBRARIES ramone_gaits)
endforeach()

# The scenarios of robust evaluation, their RNG and the sim-gate's verdict (pure, no simulation).
foreach(unit rng scenario sim_gate)
  ramone_test(${unit}_test SOURCES ${unit}_test.cc LIBRARIES ramone_scenarios)
endforeach()

ramone_test(episode_main_test SOURCES episode_main_test.cc LIBRARIES ramone_gaits
            NEEDS RAMONE_EPISODE_BIN=ramone-episode)
# --run reads the committed robust sweep's run directory.
target_compile_definitions(episode_main_test PRIVATE RAMONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
