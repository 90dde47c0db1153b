# Integration tests: real ramone-coordinator and ramone-worker processes over loopback DDS,
# the analytic 4-D Rosenbrock job, one DDS domain id per test (20..29).
add_executable(dds_intruder dds_intruder.cc)
target_link_libraries(dds_intruder PRIVATE ramone_dds CLI11::CLI11)
ramone_warnings(dds_intruder)

# A participant that reads, publishes or forges on a job's topics (the security tests).
add_executable(dds_probe dds_probe.cc)
target_link_libraries(dds_probe PRIVATE ramone_dds CLI11::CLI11)
ramone_warnings(dds_probe)

function(ramone_integration_test name domain)
  add_test(NAME integration.${name}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
                   $<TARGET_FILE:ramone-coordinator> $<TARGET_FILE:ramone-worker>
                   $<TARGET_FILE:dds_intruder>
                   ${PROJECT_SOURCE_DIR}/deploy/jobs/analytic-rosenbrock.textproto ${domain})
  set_tests_properties(integration.${name} PROPERTIES
    ENVIRONMENT "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI}" TIMEOUT 300)
endfunction()

ramone_integration_test(worker_count_test 20)
ramone_integration_test(worker_failure_test 21)
ramone_integration_test(coordinator_resume_test 22)
ramone_integration_test(noise_test 23)
ramone_integration_test(sim_workers_test 24)
ramone_integration_test(command_line_test 25)
ramone_integration_test(many_workers_test 26)

# Mutated shipped configs and command lines (seeded, bounded; in-process runs, domain 57 unused).
add_test(NAME integration.fuzz_config_test
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_config_test.py
                 $<TARGET_FILE:ramone-coordinator> $<TARGET_FILE:ramone-worker>
                 $<TARGET_FILE:dds_intruder>
                 ${PROJECT_SOURCE_DIR}/deploy/jobs/analytic-rosenbrock.textproto 57
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(integration.fuzz_config_test PROPERTIES
  ENVIRONMENT "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI}" TIMEOUT 600)
ramone_integration_test(robust_workers_test 45)
# The robot worker and the emulator (loopback UDP; DDS domain 65).
ramone_integration_test(robot_cli_test 65)
# The robot stage with a sim worker and a robot worker on the emulator (domain 66).
ramone_integration_test(robot_validation_test 66)
set_tests_properties(integration.robot_validation_test PROPERTIES TIMEOUT 600)

# The report of a tiny real sweep: figures, gaits, report.html, rendered in headless Chromium.
add_test(NAME integration.report_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE_DIR:ramone-coordinator> ${CMAKE_CURRENT_BINARY_DIR}/report_test)
set_tests_properties(integration.report_test PROPERTIES TIMEOUT 300)

# Deployment: DDS Security (domains 75..79); scripts/make-certs makes the certificates.
ramone_integration_test(security_test 75)
ramone_integration_test(security_impersonation_test 76)

# Deployment: three test hosts in network namespaces (domain 80) and a one-node Slurm cluster of
# the test's own (domain 81); both need root and exit 77 (skipped, saying why) without it.
ramone_integration_test(netns_test 80)
set_tests_properties(integration.netns_test PROPERTIES SKIP_RETURN_CODE 77)
ramone_integration_test(slurm_test 81)
set_tests_properties(integration.slurm_test PROPERTIES SKIP_RETURN_CODE 77)

# Kubernetes manifests without a cluster: static checks, then the pods' command lines run as
# processes on loopback (domain 82).
ramone_integration_test(kubernetes_test 82)
set_tests_properties(integration.kubernetes_test PROPERTIES SKIP_RETURN_CODE 77)
# The systemd worker unit: verified, its ExecStart run for two instances (domain 85).
ramone_integration_test(systemd_unit_test 85)
