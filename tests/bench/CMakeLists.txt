# Benchmarks (Google Benchmark); run by hand, not by ctest: see docs/benchmarks.md for the commands.
add_executable(sim_step_bench sim_step_bench.cc)
target_link_libraries(sim_step_bench PRIVATE ramone_sim PkgConfig::ODE benchmark::benchmark)
ramone_warnings(sim_step_bench)

# One 7 s walking episode at 0.4 m/s: controller overhead against the physics alone; a robust
# candidate's scenario tasks through the sim backend.
add_executable(episode_bench episode_bench.cc)
target_link_libraries(episode_bench PRIVATE ramone_worker_sim ramone_scenarios ramone_gaits
                                            benchmark::benchmark)
ramone_warnings(episode_bench)

# The service over loopback DDS with real worker processes: analytic throughput, coordinator
# CPU per evaluation, sim scaling with 1 and 2 workers.
add_executable(dds_bench dds_bench.cc)
target_link_libraries(dds_bench PRIVATE ramone_coordinator_dds ramone_gaits benchmark::benchmark)
target_compile_definitions(dds_bench PRIVATE RAMONE_WORKER_BINARY="$<TARGET_FILE:ramone-worker>")
add_dependencies(dds_bench ramone-worker)
ramone_warnings(dds_bench)

# The robot backend's 1 kHz loop against the emulator: cycle start error over whole trials.
add_executable(robot_loop_bench robot_loop_bench.cc)
target_link_libraries(robot_loop_bench PRIVATE ramone_worker_robot ramone_gaits CLI11::CLI11)
ramone_warnings(robot_loop_bench)

# CMA-ES convergence on the analytic functions (docs/benchmarks.md, docs/robustness.md).
add_executable(ramone-cma-bench cma_bench.cc)
target_link_libraries(ramone-cma-bench PRIVATE ramone_cmaes ramone_worker_analytic CLI11::CLI11)
ramone_warnings(ramone-cma-bench)
