# coordinator/ targets
add_library(ramone_coordinator_eval STATIC local_evaluator.cc)
target_link_libraries(ramone_coordinator_eval PUBLIC ramone_proto Threads::Threads)
ramone_warnings(ramone_coordinator_eval)

add_library(ramone_cmaes STATIC rng.cc cmaes.cc stop_criteria.cc)
target_link_libraries(ramone_cmaes PUBLIC ramone_proto Eigen3::Eigen spdlog::spdlog)
ramone_warnings(ramone_cmaes)

# The convergence benchmark (source in tests/bench).
add_executable(ramone-cma-bench ${PROJECT_SOURCE_DIR}/tests/bench/cma_bench.cc)
target_link_libraries(ramone-cma-bench PRIVATE ramone_cmaes ramone_worker_analytic CLI11::CLI11)
ramone_warnings(ramone-cma-bench)
