# worker/robot/: the UDP link to the robot (docs/robot-protocol.md), its emulator, pacing and safety.
add_library(ramone_robot STATIC
  clock.cc
  emulator.cc
  operator_console.cc
  paced_robot.cc
  protocol.cc
  supervisor.cc
  trial_limiter.cc
  trial_limits.cc
  trial_trace.cc
  udp_robot.cc
  udp_socket.cc)
target_link_libraries(ramone_robot PUBLIC ramone_control ramone_sim spdlog::spdlog
  Threads::Threads)
ramone_layer(ramone_robot worker)
ramone_warnings(ramone_robot)

add_executable(ramone-robot-emulator emulator_main.cc)
target_link_libraries(ramone-robot-emulator PRIVATE ramone_robot CLI11::CLI11 spdlog::spdlog)
ramone_warnings(ramone-robot-emulator)
