# coordinator/ targets
add_library(ramone_coordinator_eval STATIC local_evaluator.cc)
target_link_libraries(ramone_coordinator_eval PUBLIC ramone_proto Threads::Threads)
ramone_warnings(ramone_coordinator_eval)

# The evaluator over DDS workers.
add_library(ramone_coordinator_dds STATIC dds_evaluator.cc worker_spawner.cc)
target_link_libraries(ramone_coordinator_dds PUBLIC ramone_dds)
ramone_warnings(ramone_coordinator_dds)
