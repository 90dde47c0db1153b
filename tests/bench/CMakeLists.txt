# tests/bench: Google Benchmark programs for the speed targets (not timed tests).
add_executable(episode_bench episode_bench.cc)
target_link_libraries(episode_bench PRIVATE ramone_gaits benchmark::benchmark)
ramone_warnings(episode_bench)
