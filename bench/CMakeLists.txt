# Performance lives here, never in unit tests. Run: build/bench/rollout_bench
add_executable(rollout_bench rollout_bench.cc)
target_link_libraries(rollout_bench PRIVATE kinetune::toolbox benchmark::benchmark kinetune_warnings)
