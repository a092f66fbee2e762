# kinetune's ABC against pagmo's bee_colony, and pagmo's comparators beside CFA-ABC:
#   build/validation/pagmo/abc_vs_pagmo --help, build/validation/pagmo/pagmo_comparators --help,
# and the cmaes timing of docs/pagmo.md: build/validation/pagmo/cmaes_timing --help
foreach(program abc_vs_pagmo pagmo_comparators)
  add_executable(${program} ${program}.cc)
  target_link_libraries(${program} PRIVATE kinetune_validation kinetune::solvers_pagmo
                        kinetune_warnings)
endforeach()
add_executable(cmaes_timing cmaes_timing.cc)
target_link_libraries(cmaes_timing PRIVATE kinetune::toolbox kinetune::solvers_pagmo CLI11::CLI11
                      kinetune_warnings)

if(BUILD_TESTING)
  set(smoke_dir ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  add_test(NAME validation.abc_vs_pagmo_smoke
           COMMAND abc_vs_pagmo --seeds 2 --threads 1 --dimension 5 --evaluations 400
                   --case-evaluations 200 --out-dir ${smoke_dir})
  add_test(NAME validation.pagmo_comparators_smoke
           COMMAND pagmo_comparators --seeds 1 --cmaes-seeds 1 --threads 1 --evaluations 100
                   --out-dir ${smoke_dir})
  set_tests_properties(validation.abc_vs_pagmo_smoke validation.pagmo_comparators_smoke
                       PROPERTIES LABELS validation)
endif()
