# worker/ targets
add_library(ramone_worker_analytic STATIC analytic_backend.cc)
target_link_libraries(ramone_worker_analytic PUBLIC ramone_proto)
ramone_warnings(ramone_worker_analytic)
