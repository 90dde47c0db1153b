# sim/: the RAMone model in ODE.
add_library(ramone_sim STATIC
  actuator.cc
  contacts.cc
  electrics.cc
  kinematics.cc
  model_params.cc
  simulation.cc
  standing.cc
  state.cc
  trace_writer.cc)
target_link_libraries(ramone_sim PUBLIC ramone_proto PRIVATE PkgConfig::ODE)
ramone_layer(ramone_sim sim)
ramone_warnings(ramone_sim)

# Drop-and-stand: the robot dropped from a few cm with its motors holding a standing pose.
add_executable(ramone-drop drop_main.cc)
target_link_libraries(ramone-drop PRIVATE ramone_sim CLI11::CLI11 spdlog::spdlog)
ramone_warnings(ramone-drop)
