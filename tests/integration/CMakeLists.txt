# Integration tests: real ramone-coordinator and ramone-worker processes over loopback DDS,
# the analytic 4-D Rosenbrock job, one DDS domain id per test (20..29).
add_executable(dds_intruder dds_intruder.cc)
target_link_libraries(dds_intruder PRIVATE ramone_dds CLI11::CLI11)
ramone_warnings(dds_intruder)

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
ramone_integration_test(robust_workers_test 45)

# The report of a tiny real sweep: figures, gaits, report.html, rendered in headless Chromium.
add_test(NAME integration.report_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE_DIR:ramone-coordinator> ${CMAKE_CURRENT_BINARY_DIR}/report_test)
set_tests_properties(integration.report_test PROPERTIES TIMEOUT 300)
