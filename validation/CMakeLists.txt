# The paper's numbers reproduced: one program per study, each a grid of the toolbox's study
# engine (kinetune/toolbox/study/grid.h) writing Markdown tables and the CSV of every run to
# validation/results/ (see validation/README.md). kinetune_validation is what the programs share
# beyond the engine: their options, the paper problems, the tables (program.h) and the
# textbook baselines (baselines.h).
add_library(kinetune_validation STATIC program.cc baselines.cc)
target_link_libraries(kinetune_validation PUBLIC kinetune::toolbox CLI11::CLI11
                      PRIVATE kinetune_warnings)
target_include_directories(kinetune_validation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(kinetune_validation PRIVATE
  KINETUNE_VALIDATION_RESULTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/results")

foreach(program explore case_studies equal_evaluations floor ablation table1)
  add_executable(${program} ${program}.cc)
  target_link_libraries(${program} PRIVATE kinetune_validation kinetune_warnings)
endforeach()

# Smoke tests: every program on a tiny budget, writing to the build tree, so that none rots.
if(BUILD_TESTING)
  set(smoke_dir ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  add_test(NAME validation.case_studies_smoke
           COMMAND case_studies --seeds 1 --threads 1 --out-dir ${smoke_dir})
  add_test(NAME validation.equal_evaluations_smoke
           COMMAND equal_evaluations --seeds 1 --threads 1 --evaluations 1000 --out-dir ${smoke_dir})
  add_test(NAME validation.ablation_smoke
           COMMAND ablation --seeds 1 --threads 2 --evaluations 500 --out-dir ${smoke_dir})
  add_test(NAME validation.table1_smoke
           COMMAND table1 --seeds 1 --threads 1 --dimension 5 --out-dir ${smoke_dir})
  add_test(NAME validation.floor_smoke
           COMMAND floor --seeds 1 --random-starts 1 --iterations 20 --threads 1 --out-dir ${smoke_dir})
  add_test(NAME validation.explore_smoke
           COMMAND explore --problems sphere-5,circle --seeds 2 --set max_evaluations=300
                   --variant "p preset=paper" --variant "k preset=kinetune" --quiet)
  set_tests_properties(validation.case_studies_smoke validation.equal_evaluations_smoke
                       validation.ablation_smoke validation.table1_smoke validation.floor_smoke
                       validation.explore_smoke PROPERTIES LABELS validation)
endif()

# Studies of the optional components, each in its own folder.
if(KINETUNE_WITH_CVODE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cvode/CMakeLists.txt)
  add_subdirectory(cvode)
endif()
if(KINETUNE_WITH_CERES AND KINETUNE_WITH_IPOPT AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bound/CMakeLists.txt)
  add_subdirectory(bound)
endif()
if(KINETUNE_WITH_PAGMO AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pagmo/CMakeLists.txt)
  add_subdirectory(pagmo)
endif()
