# The pagmo adapters: the solver conformance suite for each pagmo_* solver, their own
# tests, and the CLI and validation smoke runs. Without pagmo, one test reports the skip.
if(NOT TARGET kinetune::solvers_pagmo)
  message(STATUS "kinetune: pagmo tests skipped (built without pagmo)")
  kinetune_add_test_binary(pagmo_test pagmo_missing_test.cc)
  return()
endif()
kinetune_add_test_binary(pagmo_test
  pagmo_conformance_test.cc
  pagmo_solvers_test.cc
  pagmo_budget_test.cc
  pagmo_cli_test.cc)
target_include_directories(pagmo_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/tests/solvers)
# The oracle tests call pagmo directly.
target_link_libraries(pagmo_test PRIVATE kinetune::solvers_pagmo Pagmo::pagmo)
