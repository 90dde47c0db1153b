# worker/ targets
# The backend interface (worker/backend.h), header only: what the coordinator's evaluators and
# the worker's service run tasks on.
add_library(ramone_worker_backend INTERFACE)
target_link_libraries(ramone_worker_backend INTERFACE ramone_proto)
ramone_layer(ramone_worker_backend worker)

# The per-thread backend pool: the coordinator's in-process threads and a worker's slots.
add_library(ramone_worker_pool STATIC backend_pool.cc)
target_link_libraries(ramone_worker_pool PUBLIC ramone_worker_backend Threads::Threads)
ramone_warnings(ramone_worker_pool)

add_subdirectory(robot)
add_library(ramone_worker_analytic STATIC analytic_backend.cc)
target_link_libraries(ramone_worker_analytic PUBLIC ramone_worker_backend)
ramone_warnings(ramone_worker_analytic)

add_library(ramone_worker_sim STATIC sim_backend.cc task_check.cc)
target_link_libraries(ramone_worker_sim PUBLIC ramone_worker_backend ramone_control ramone_sim)
ramone_warnings(ramone_worker_sim)

# The robot backend and its own run of the sim-gate (robot/trial_gate.cc: the sim backend and
# the gate and scenario code the coordinator's robot stage runs too, control/sim_gate.h and
# control/scenario.h in ramone_scenarios, so that the robot worker's gate is the coordinator's
# without the worker depending on the coordinator).
add_library(ramone_worker_robot STATIC robot_backend.cc robot/trial_gate.cc)
target_link_libraries(ramone_worker_robot PUBLIC ramone_worker_backend ramone_robot ramone_control
                      ramone_worker_sim ramone_scenarios)
ramone_warnings(ramone_worker_robot)

# The one factory of sim and analytic backends: the worker's slots and the coordinator's threads.
add_library(ramone_worker_factory STATIC backend_factory.cc)
target_link_libraries(ramone_worker_factory PUBLIC ramone_worker_backend
                      PRIVATE ramone_worker_sim ramone_worker_analytic ramone_gaits)
ramone_warnings(ramone_worker_factory)

# The worker's side of the wire, and the worker process.
add_library(ramone_worker_service STATIC worker_service.cc)
target_link_libraries(ramone_worker_service PUBLIC ramone_worker_pool ramone_dds)
ramone_warnings(ramone_worker_service)

add_executable(ramone-worker main.cc)
target_link_libraries(ramone-worker PRIVATE ramone_worker_service ramone_worker_factory
                                            ramone_worker_robot ramone_gaits CLI11::CLI11)
target_compile_definitions(ramone-worker PRIVATE RAMONE_VERSION="${PROJECT_VERSION}")
ramone_warnings(ramone-worker)
