# sim/ unit and physics tests: one program per unit, named after it.
foreach(unit actuator contacts electrics kinematics model_params simulation standing state
    trace_writer)
  ramone_test(sim_${unit}_test SOURCES ${unit}_test.cc LIBRARIES ramone_sim TIMEOUT 120)
endforeach()
