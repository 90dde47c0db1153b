# proto/ tests: the DDS binding. Each program is one ctest test with a DDS domain id of its own.
foreach(name dds_check_test dds_config_test dds_participant_test dds_channel_test
    dds_waitset_test)
  ramone_test(${name} SOURCES ${name}.cc LIBRARIES ramone_dds DDS_DOMAIN TIMEOUT 60)
endforeach()

# Serialisation helpers (no DDS).
ramone_test(deterministic_bytes_test SOURCES deterministic_bytes_test.cc LIBRARIES ramone_proto)
ramone_test(zlib_codec_test SOURCES zlib_codec_test.cc LIBRARIES ramone_proto)
ramone_test(textproto_test SOURCES textproto_test.cc LIBRARIES ramone_proto)
