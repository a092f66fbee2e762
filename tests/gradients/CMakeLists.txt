# Derivatives of the closed loop, the gradient checker, the open-loop problem and the
# gradient-based solvers (issue 4). The Jet cross-check needs Ceres' headers; the solver tests
# need the adapters that were built.
set(gradient_test_sources
  derivative_allocation_test.cc
  local_solver_conformance_test.cc
  open_loop_bound_test.cc
  solver_composites_test.cc
  tracking_gradient_test.cc)
if(TARGET kinetune::solvers_ceres)
  list(APPEND gradient_test_sources ceres_solver_test.cc)
endif()
if(TARGET kinetune::solvers_ipopt)
  list(APPEND gradient_test_sources ipopt_solver_test.cc deterministic_blas_test.cc)
endif()
kinetune_add_test_binary(gradients_test ${gradient_test_sources})
if(TARGET kinetune::solvers_ceres)
  target_link_libraries(gradients_test PRIVATE kinetune::solvers_ceres)
  target_compile_definitions(gradients_test PRIVATE KINETUNE_TEST_WITH_CERES)
endif()
if(TARGET kinetune::solvers_ipopt)
  target_link_libraries(gradients_test PRIVATE kinetune::solvers_ipopt)
  target_compile_definitions(gradients_test PRIVATE KINETUNE_TEST_WITH_IPOPT)
  # deterministic_blas.h is the adapter's private header.
  target_include_directories(gradients_test PRIVATE ${PROJECT_SOURCE_DIR}/solvers/ipopt/src)
endif()
