# tests/worker/robot: the protocol, the emulator, the UDP link, pacing and the safety supervisor.
# Loopback only (127.0.0.1); real-time tests are short.
foreach(unit protocol emulator udp_robot paced_robot supervisor trial_limiter trial_trace
    operator_console)
  ramone_test(${unit}_test SOURCES ${unit}_test.cc LIBRARIES ramone_robot ramone_gaits)
endforeach()

# The monotonic clock and absolute sleeps the 1 kHz loop is paced by.
ramone_test(clock_test SOURCES clock_test.cc LIBRARIES ramone_robot)
