# Integration tests: real ramone-coordinator and ramone-worker processes over loopback DDS,
# most on the analytic 4-D Rosenbrock job, each on a DDS domain of its own
# (tests/dds_domains.cmake).
add_executable(dds_intruder dds_intruder.cc)
target_link_libraries(dds_intruder PRIVATE ramone_dds CLI11::CLI11)
ramone_warnings(dds_intruder)

# A participant that reads, publishes or forges on a job's topics (the security tests).
add_executable(dds_probe dds_probe.cc)
target_link_libraries(dds_probe PRIVATE ramone_dds CLI11::CLI11)
ramone_warnings(dds_probe)

# A foreign participant that sends forged robot trials to a robot worker.
add_executable(robot_task_forger robot_task_forger.cc)
target_link_libraries(robot_task_forger PRIVATE ramone_dds ramone_control ramone_sim ramone_gaits
                                                CLI11::CLI11)
ramone_warnings(robot_task_forger)

# What every script gets (tests/integration/harness.py): coordinator, worker, intruder, job, domain.
set(RAMONE_INTEGRATION_ARGS $<TARGET_FILE:ramone-coordinator> $<TARGET_FILE:ramone-worker>
    $<TARGET_FILE:dds_intruder> ${PROJECT_SOURCE_DIR}/deploy/jobs/analytic-rosenbrock.textproto
    @DOMAIN@)

# The service: worker counts, killed and stopped workers, a killed coordinator, noise on the
# topics, 32 workers, misbehaving peers, signals, walking episodes on sim workers, robust evaluation on workers; the robot
# worker and the emulator (loopback UDP); DDS Security (scripts/make-certs makes the
# certificates).
foreach(name worker_count_test worker_failure_test coordinator_resume_test noise_test
    sim_workers_test command_line_test many_workers_test misbehaving_peers_test signals_test
    robust_workers_test restart_workers_test codesign_workers_test robot_cli_test
    robot_forged_task_test security_test security_impersonation_test)
  ramone_test(${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
              ${RAMONE_INTEGRATION_ARGS} DDS_DOMAIN)
endforeach()

# Deployment: three test hosts in network namespaces and a one-node Slurm cluster of the test's
# own need root; Kubernetes manifests are checked statically, then the pods' command lines run as
# processes on loopback; the systemd worker unit is verified (systemd-analyze) and its ExecStart
# run for two instances. Each exits 77 (skipped, saying why) when it cannot run here.
foreach(name netns_test slurm_test kubernetes_test systemd_unit_test)
  ramone_test(${name} COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
              ${RAMONE_INTEGRATION_ARGS} DDS_DOMAIN SKIP_RETURN_CODE 77)
endforeach()

# The robot stage of a job: a sim worker and a robot worker on the emulator together.
ramone_test(robot_validation_test COMMAND ${Python3_EXECUTABLE}
            ${CMAKE_CURRENT_SOURCE_DIR}/robot_validation_test.py ${RAMONE_INTEGRATION_ARGS}
            DDS_DOMAIN TIMEOUT 600)

# Mutated shipped configs and command lines (seeded, bounded; in-process runs).
ramone_test(fuzz_config_test COMMAND ${Python3_EXECUTABLE}
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_config_test.py ${RAMONE_INTEGRATION_ARGS}
            ${PROJECT_SOURCE_DIR} DDS_DOMAIN TIMEOUT 600)

# The report of a tiny real sweep (in-process): figures, gaits, report.html, rendered in
# headless Chromium.
ramone_test(report_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.py ${PROJECT_SOURCE_DIR}
            $<TARGET_FILE_DIR:ramone-coordinator> ${CMAKE_CURRENT_BINARY_DIR}/report_test)

# scripts/offtraining's table from a hand-written two-speed run: falling gains against walking.
ramone_test(offtraining_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/offtraining_test.py
            ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:ramone-episode>
            ${CMAKE_CURRENT_BINARY_DIR}/offtraining_test)

# scripts/codesign-config's stage starts from a hand-written results.json, with and without
# --design.
ramone_test(codesign_config_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/codesign_config_test.py
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/codesign_config_test)

# scripts/validation-cases on the committed robust sweep at 0.2 m/s: results.json's count.
ramone_test(validation_cases_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/validation_cases_test.py
            ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:ramone-episode>
            ${CMAKE_CURRENT_BINARY_DIR}/validation_cases_test)

# README.md and docs/ against the build and the tree: every build/bin command's program and
# options exist (its --help), every path written exists, no prose counts tests or lines.
ramone_test(docs_test COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs_test.py
            ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:ramone-coordinator>)

ramone_test_costs(integration.fuzz_config_test 56 integration.robot_validation_test 32
                  integration.slurm_test 15 integration.misbehaving_peers_test 14
                  integration.netns_test 13 integration.validation_cases_test 11
                  integration.restart_workers_test 10
                  integration.report_test 9 integration.codesign_workers_test 8
                  integration.worker_failure_test 8 integration.robot_forged_task_test 8
                  integration.robust_workers_test 8)
