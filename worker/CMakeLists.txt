# worker/ targets
add_library(ramone_worker_analytic STATIC analytic_backend.cc)
target_link_libraries(ramone_worker_analytic PUBLIC ramone_proto)
ramone_warnings(ramone_worker_analytic)

# The worker's side of the wire, and the worker process.
add_library(ramone_worker_service STATIC worker_service.cc)
target_link_libraries(ramone_worker_service PUBLIC ramone_dds Threads::Threads)
ramone_warnings(ramone_worker_service)

add_executable(ramone-worker main.cc)
target_link_libraries(ramone-worker PRIVATE ramone_worker_service ramone_worker_analytic
                                            CLI11::CLI11)
target_compile_definitions(ramone-worker PRIVATE RAMONE_VERSION="${PROJECT_VERSION}")
ramone_warnings(ramone-worker)
