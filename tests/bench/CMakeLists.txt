# Benchmarks (Google Benchmark); run by hand, not by ctest: see the README for the command.
add_executable(sim_step_bench sim_step_bench.cc)
target_link_libraries(sim_step_bench PRIVATE ramone_sim PkgConfig::ODE benchmark::benchmark)
ramone_warnings(sim_step_bench)
