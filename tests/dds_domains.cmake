# Every DDS domain id the tests use, in one table: ctest name, then domain id. A test declared
# with ramone_test(... DDS_DOMAIN) takes its id from here; configuring fails when a test that
# asks for one is missing from the table or when two tests share an id.
#
# Ranges, disjoint (new ids go into the owner's range):
#   10-19  proto/, worker/ and coordinator/ programs    20-26  integration (the service)
#   27-29  sweep restart      30-34  co-design          35-44  free
#   45-54  robust evaluation  55-57  operations         58-60  config ranges
#   61-64  DDS flood          65-66  hardware (robot command line, robot validation)
#   67-74  hardware (sim-gate, robot link)              75-76  deployment: DDS Security
#   77-79  DDS flood and security
#   80-89  deployment (network namespaces, Slurm, Kubernetes, systemd)
#   90-99  structure
#   100-109 tests/bench/dds_bench, run by hand: --domain D (default 100) uses D..D+9
set(RAMONE_DDS_DOMAINS
  proto.dds_check_test 10
  proto.dds_config_test 11
  proto.dds_participant_test 12
  proto.dds_channel_test 13
  proto.dds_waitset_test 14
  worker.worker_service_test 15
  coordinator.dds_evaluator_test 16
  coordinator.worker_spawner_test 17
  coordinator.gait_library_main_test 18
  integration.worker_count_test 20
  integration.worker_failure_test 21
  integration.coordinator_resume_test 22
  integration.noise_test 23
  integration.sim_workers_test 24
  integration.command_line_test 25
  integration.many_workers_test 26
  integration.restart_workers_test 27
  integration.robust_workers_test 45
  integration.codesign_workers_test 30
  integration.misbehaving_peers_test 55
  integration.signals_test 56
  integration.fuzz_config_test 57
  integration.robot_cli_test 65
  integration.robot_validation_test 66
  integration.robot_forged_task_test 67
  integration.security_test 75
  integration.security_impersonation_test 76
  integration.netns_test 80
  integration.slurm_test 81
  integration.kubernetes_test 82
  integration.systemd_unit_test 85
)
