# coordinator/ targets
add_library(ramone_coordinator_eval STATIC local_evaluator.cc)
target_link_libraries(ramone_coordinator_eval PUBLIC ramone_worker_pool)
ramone_layer(ramone_coordinator_eval coordinator)
ramone_warnings(ramone_coordinator_eval)

# CMA-ES: the strategy, its stop criteria and the search transform.
add_library(ramone_cmaes STATIC cmaes.cc stop_criteria.cc search_space.cc median.cc)
target_link_libraries(ramone_cmaes PUBLIC ramone_scenarios ramone_proto Eigen3::Eigen
                      spdlog::spdlog)
ramone_layer(ramone_cmaes coordinator)
ramone_warnings(ramone_cmaes)

# The job config resolved (defaults, overrides, ranges) with its restart rule, robot stage and
# final selection rule.
add_library(ramone_job_config STATIC job_config.cc restart_rule.cc robot_validation.cc
            final_selection.cc)
target_link_libraries(ramone_job_config PUBLIC ramone_cmaes PRIVATE ramone_control)
ramone_warnings(ramone_job_config)

# A run's files: results.json and evaluations.csv, checkpoints, robot traces, written durably.
add_library(ramone_run_files STATIC results_writer.cc checkpoint_store.cc trace_store.cc
            durable_file.cc)
target_link_libraries(ramone_run_files PUBLIC ramone_job_config PRIVATE ramone_control)
ramone_warnings(ramone_run_files)

# The speed sweep: one CMA-ES run per speed over an evaluator, robust validation, the robot stage.
add_library(ramone_sweep STATIC sweep.cc)
target_link_libraries(ramone_sweep PUBLIC ramone_run_files PRIVATE ramone_control)
ramone_warnings(ramone_sweep)

add_library(ramone_coordinator_backends STATIC backend_factory.cc)
target_link_libraries(ramone_coordinator_backends PUBLIC ramone_coordinator_eval ramone_sweep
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
target_link_libraries(ramone_gait_writer PUBLIC ramone_job_config ramone_control)
ramone_layer(ramone_gait_writer coordinator)
ramone_warnings(ramone_gait_writer)
add_executable(ramone-gait-library gait_library_main.cc)
target_link_libraries(ramone-gait-library PRIVATE ramone_gait_writer ramone_run_files ramone_gaits
                                                  CLI11::CLI11
                                                  spdlog::spdlog)
ramone_warnings(ramone-gait-library)

# The evaluator over DDS workers.
add_library(ramone_coordinator_dds STATIC dds_evaluator.cc worker_binding.cc worker_table.cc
            scheduler.cc worker_spawner.cc)
target_link_libraries(ramone_coordinator_dds PUBLIC ramone_dds)
ramone_layer(ramone_coordinator_dds coordinator)
ramone_warnings(ramone_coordinator_dds)
