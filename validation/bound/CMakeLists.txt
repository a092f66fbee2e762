# The open-loop lower bound of J, and Ceres / Ipopt fits of the paper's network
# beside CFA-ABC and the bound: build/validation/bound/bound --help,
# build/validation/bound/gradient_fits --help
foreach(program bound gradient_fits)
  add_executable(${program} ${program}.cc)
  target_link_libraries(${program} PRIVATE kinetune_validation kinetune_warnings)
  foreach(adapter ceres ipopt)
    if(TARGET kinetune::solvers_${adapter})
      target_link_libraries(${program} PRIVATE kinetune::solvers_${adapter})
    endif()
  endforeach()
endforeach()

# The comparison of gradient-based fits with CFA-ABC (15 seeds, both cases, the bound's gaps, a convergence plot) and the
# generalisation study, grids of the toolbox's study engine (kinetune/toolbox/study/grid.h).
foreach(program gradient_comparison generalisation)
  add_executable(${program} ${program}.cc)
  target_link_libraries(${program} PRIVATE kinetune_validation kinetune::solvers_ceres
                        kinetune::solvers_ipopt kinetune_warnings)
  target_compile_definitions(${program} PRIVATE KINETUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# Smoke tests: tiny budgets, writing to the build tree, so that neither program rots.
if(BUILD_TESTING)
  set(bound_smoke_dir ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  add_test(NAME validation.gradient_comparison_smoke
           COMMAND gradient_comparison --seeds 1 --threads 2 --max-iterations 3 --multi-starts 2
                   --bound-starts 1 --no-plot --out-dir ${bound_smoke_dir})
  add_test(NAME validation.generalisation_smoke
           COMMAND generalisation --seeds 1 --paths 2 --budget 300 --kanayama-budget 100
                   --out-dir ${bound_smoke_dir})
  set_tests_properties(validation.gradient_comparison_smoke validation.generalisation_smoke
                       PROPERTIES LABELS validation)
endif()
