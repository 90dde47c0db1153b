# proto/ tests: the DDS binding. Each test binary is one ctest test with a DDS
# domain id of its own (10..19) and the loopback config.
function(ramone_proto_test name domain)
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ramone_dds GTest::gtest_main)
  ramone_warnings(${name})
  add_test(NAME proto.${name} COMMAND ${name})
  set_tests_properties(proto.${name} PROPERTIES
    ENVIRONMENT "CYCLONEDDS_URI=${RAMONE_TEST_DDS_URI};RAMONE_TEST_DOMAIN=${domain}"
    TIMEOUT 60)
endfunction()

ramone_proto_test(dds_check_test 10)
ramone_proto_test(dds_config_test 11)
ramone_proto_test(dds_participant_test 12)
ramone_proto_test(dds_channel_test 13)
ramone_proto_test(dds_waitset_test 14)
