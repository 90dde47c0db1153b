# coordinator/ targets
add_library(ramone_coordinator_eval STATIC local_evaluator.cc)
target_link_libraries(ramone_coordinator_eval PUBLIC ramone_worker_pool)
ramone_layer(ramone_coordinator_eval coordinator)
ramone_warnings(ramone_coordinator_eval)

# CMA-ES, stop criteria, search transform, job config and the sweep.
add_library(ramone_cmaes STATIC cmaes.cc stop_criteria.cc search_space.cc job_config.cc
            durable_file.cc median.cc results_writer.cc checkpoint_store.cc
            robot_validation.cc trace_store.cc restart_rule.cc sweep.cc)
target_link_libraries(ramone_cmaes PUBLIC ramone_scenarios ramone_proto Eigen3::Eigen
                      spdlog::spdlog PRIVATE ramone_control)
ramone_layer(ramone_cmaes coordinator)
ramone_warnings(ramone_cmaes)

add_library(ramone_coordinator_backends STATIC backend_factory.cc)
target_link_libraries(ramone_coordinator_backends PUBLIC ramone_coordinator_eval ramone_cmaes
                      ramone_worker_factory)
ramone_warnings(ramone_coordinator_backends)

add_executable(ramone-coordinator main.cc)
target_link_libraries(ramone-coordinator PRIVATE ramone_coordinator_backends ramone_coordinator_dds
                                                 ramone_gaits
                                                 CLI11::CLI11)
# --spawn-workers starts the ramone-worker next to this binary.
add_dependencies(ramone-coordinator ramone-worker)
ramone_warnings(ramone-coordinator)

# The gait library writer: a gait design run's results to control/gaits/gaits.textproto.
add_library(ramone_gait_writer STATIC gait_library_writer.cc)
target_link_libraries(ramone_gait_writer PUBLIC ramone_cmaes ramone_control)
ramone_layer(ramone_gait_writer coordinator)
ramone_warnings(ramone_gait_writer)
add_executable(ramone-gait-library gait_library_main.cc)
target_link_libraries(ramone-gait-library PRIVATE ramone_gait_writer ramone_gaits CLI11::CLI11
                                                  spdlog::spdlog)
ramone_warnings(ramone-gait-library)

# The convergence benchmark (source in tests/bench).
add_executable(ramone-cma-bench ${PROJECT_SOURCE_DIR}/tests/bench/cma_bench.cc)
target_link_libraries(ramone-cma-bench PRIVATE ramone_cmaes ramone_worker_analytic CLI11::CLI11)
ramone_warnings(ramone-cma-bench)

# The evaluator over DDS workers.
add_library(ramone_coordinator_dds STATIC dds_evaluator.cc worker_binding.cc worker_table.cc
            scheduler.cc worker_spawner.cc)
target_link_libraries(ramone_coordinator_dds PUBLIC ramone_dds)
ramone_layer(ramone_coordinator_dds coordinator)
ramone_warnings(ramone_coordinator_dds)
