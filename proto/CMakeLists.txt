# The schema for wire messages, configs, checkpoints and results, one file per layer (each
# imports the ones below it), all in package ramone.pb. A unit includes the generated headers of
# the messages it names ("proto/task.pb.h"), so a change to results.proto recompiles only the
# units that name a results.json message.
add_library(ramone_proto STATIC model.proto gait.proto episode.proto scenario.proto job.proto
  task.proto checkpoint.proto results.proto
  deterministic_bytes.cc field_ranges.cc textproto.cc zlib_codec.cc)
protobuf_generate(TARGET ramone_proto LANGUAGE cpp)
target_include_directories(ramone_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_BINARY_DIR})
target_link_libraries(ramone_proto PUBLIC protobuf::libprotobuf PRIVATE ZLIB::ZLIB spdlog::spdlog)
ramone_layer(ramone_proto proto)

# envelope.idl: the DDS envelope around Protobuf bodies, compiled by idlc into
# build/proto/envelope.{h,c} ("proto/envelope.h").
# Compiled on its own, without the project's warnings (generated code).
idlc_generate(TARGET ramone_envelope_idl FILES envelope.idl)
add_library(ramone_envelope STATIC)
target_link_libraries(ramone_envelope PRIVATE ramone_envelope_idl PUBLIC CycloneDDS::ddsc)

# The DDS binding shared by coordinator and worker: participant, QoS, typed
# Protobuf channels, waitsets.
add_library(ramone_dds STATIC
  dds_check.cc
  dds_config.cc
  dds_participant.cc
  dds_channel.cc
  dds_waitset.cc
  writer_quota.cc)
target_link_libraries(ramone_dds
  PUBLIC ramone_proto CycloneDDS::ddsc spdlog::spdlog
  PRIVATE ramone_envelope)
target_compile_definitions(ramone_dds PRIVATE RAMONE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The generated proto/envelope.h must exist before the binding compiles.
add_dependencies(ramone_dds ramone_envelope_idl_generate)
ramone_warnings(ramone_dds)
