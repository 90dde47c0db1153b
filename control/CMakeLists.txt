# The scenarios of robust evaluation (drawing, summary), the RNG they are drawn with and the
# sim-gate's verdict: pure functions of protobuf messages, shared by the coordinator (its CMA-ES,
# sweep and robot stage) and the robot worker's own run of a gate.
add_library(ramone_scenarios STATIC rng.cc scenario.cc sim_gate.cc)
target_link_libraries(ramone_scenarios PUBLIC ramone_proto PRIVATE spdlog::spdlog)
ramone_layer(ramone_scenarios control)
ramone_warnings(ramone_scenarios)

# control/: the HZD-style walking controller, gait library, episodes and the cost.
add_library(ramone_control STATIC
  bezier.cc
  codesign.cc
  design_objective.cc
  disturbance.cc
  drive_electrics.cc
  episode.cc
  episode_cli.cc
  episode_log.cc
  episode_params.cc
  fall_reason.cc
  gains.cc
  gait_design.cc
  gait_library.cc
  hzd_controller.cc
  mock_robot.cc
  robot_interface.cc
  run_directory.cc
  score.cc
  sim_robot.cc
  standing_start.cc
  start_push.cc)
target_link_libraries(ramone_control PUBLIC ramone_sim ramone_proto
                      PRIVATE ramone_scenarios Eigen3::Eigen)
ramone_layer(ramone_control control)
ramone_warnings(ramone_control)

# The gait library control/gaits/gaits.textproto compiled in (DefaultGaitLibrary); the build
# reconfigures when the file changes. Regenerate it with the gait design job and
# ramone-gait-library (docs/controller.md).
set(RAMONE_GAITS_FILE ${CMAKE_CURRENT_SOURCE_DIR}/gaits/gaits.textproto)
if(EXISTS ${RAMONE_GAITS_FILE})
  file(READ ${RAMONE_GAITS_FILE} RAMONE_GAITS_TEXT)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RAMONE_GAITS_FILE})
else()
  set(RAMONE_GAITS_TEXT "")
endif()
configure_file(default_gaits.cc.in ${CMAKE_CURRENT_BINARY_DIR}/default_gaits.cc @ONLY)
add_library(ramone_gaits STATIC ${CMAKE_CURRENT_BINARY_DIR}/default_gaits.cc)
target_link_libraries(ramone_gaits PUBLIC ramone_control)

add_executable(ramone-episode episode_main.cc)
target_link_libraries(ramone-episode PRIVATE ramone_gaits CLI11::CLI11 spdlog::spdlog)
ramone_warnings(ramone-episode)
