# Benchmarks (Google Benchmark); run by hand, not by ctest: see the README for the command.
add_executable(sim_step_bench sim_step_bench.cc)
target_link_libraries(sim_step_bench PRIVATE ramone_sim PkgConfig::ODE benchmark::benchmark)
ramone_warnings(sim_step_bench)

# One 7 s walking episode at 0.4 m/s: controller overhead against the physics alone.
add_executable(episode_bench episode_bench.cc)
target_link_libraries(episode_bench PRIVATE ramone_gaits benchmark::benchmark)
ramone_warnings(episode_bench)
