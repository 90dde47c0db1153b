# ramone.proto: the one schema for wire messages, configs, checkpoints and results.
add_library(ramone_proto STATIC ramone.proto)
protobuf_generate(TARGET ramone_proto LANGUAGE cpp)
target_include_directories(ramone_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_BINARY_DIR})
target_link_libraries(ramone_proto PUBLIC protobuf::libprotobuf)
