# Performance lives here, never in unit tests. Run: build/bench/rollout_bench
add_executable(rollout_bench rollout_bench.cc)
target_link_libraries(rollout_bench PRIVATE kinetune::toolbox benchmark::benchmark kinetune_warnings)

# The whole paper design, serial and on 2 threads. Run: build/bench/design_bench [REPS] [PRESET]
add_executable(design_bench design_bench.cc)
target_link_libraries(design_bench PRIVATE kinetune::toolbox kinetune_warnings)

# CVODE rollout vs Euler rollout (issue 5). Run: build/bench/cvode_bench
if(KINETUNE_WITH_CVODE)
  add_executable(cvode_bench cvode_bench.cc)
  target_link_libraries(cvode_bench PRIVATE kinetune::toolbox benchmark::benchmark kinetune_warnings)
endif()

# Cost of J's gradient and of the residual Jacobian vs one rollout (issue 4). Run: build/bench/gradient_bench
add_executable(gradient_bench gradient_bench.cc)
target_link_libraries(gradient_bench PRIVATE kinetune::toolbox benchmark::benchmark kinetune_warnings)
