# tests/worker/robot: the protocol, the emulator, the UDP link, pacing and the safety supervisor.
# Loopback only (127.0.0.1); real-time tests are short.
foreach(unit protocol emulator udp_robot paced_robot supervisor trial_limiter trial_limits
    trial_trace operator_console link_attack)
  ramone_test(${unit}_test SOURCES ${unit}_test.cc LIBRARIES ramone_robot ramone_gaits)
endforeach()

# The robot worker's own run of the sim-gate (the sim backend and control/sim_gate.h), checked
# against the gate the coordinator's robot stage records for a resolved job (ramone_job_config:
# the test's, not the worker's).
ramone_test(trial_gate_test SOURCES trial_gate_test.cc
            LIBRARIES ramone_worker_robot ramone_job_config ramone_gaits)

# The monotonic clock and absolute sleeps the 1 kHz loop is paced by.
ramone_test(clock_test SOURCES clock_test.cc LIBRARIES ramone_robot)
