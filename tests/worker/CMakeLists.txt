ramone_test(analytic_backend_test SOURCES analytic_backend_test.cc
            LIBRARIES ramone_worker_analytic)
ramone_test(backend_pool_test SOURCES backend_pool_test.cc LIBRARIES ramone_worker_pool)
ramone_test(sim_backend_test SOURCES sim_backend_test.cc LIBRARIES ramone_worker_sim)
ramone_test(task_check_test SOURCES task_check_test.cc LIBRARIES ramone_worker_sim)
ramone_test(worker_backend_factory_test SOURCES backend_factory_test.cc
            LIBRARIES ramone_worker_factory ramone_control)

# The worker's side of the wire, against a fake coordinator in the same process.
ramone_test(worker_service_test SOURCES worker_service_test.cc
            LIBRARIES ramone_worker_service ramone_worker_analytic DDS_DOMAIN TIMEOUT 60)

# The robot backend against the emulator (loopback, real time, short episodes).
ramone_test(robot_backend_test SOURCES robot_backend_test.cc
            LIBRARIES ramone_worker_robot ramone_gaits)
add_subdirectory(robot)
