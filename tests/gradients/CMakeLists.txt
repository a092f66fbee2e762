# Derivatives of the closed loop, the gradient checker, the open-loop problem and the
# gradient-based solvers. The Jet cross-check needs Ceres' headers; the solver tests
# need the adapters that were built.
set(gradient_test_sources
  batched_forward_sweep_test.cc
  budget_binds_test.cc
  budget_ceiling_test.cc
  controller_kind_conformance_test.cc
  derivative_allocation_test.cc
  local_solver_conformance_test.cc
  open_loop_bound_test.cc
  practical_objective_test.cc
  receding_horizon_test.cc
  robust_design_test.cc
  solver_composites_test.cc
  tracking_gradient_test.cc)
if(TARGET kinetune::solvers_ceres)
  list(APPEND gradient_test_sources ceres_solver_test.cc)
endif()
if(TARGET kinetune::solvers_ipopt)
  list(APPEND gradient_test_sources ipopt_solver_test.cc deterministic_blas_test.cc)
endif()
kinetune_add_test_binary(gradients_test ${gradient_test_sources})

# The linear controller under every solver that was built (native, composites, adapters).
kinetune_add_test_binary(linear_tuning_test linear_tuning_test.cc)
foreach(adapter ceres ipopt pagmo)
  if(TARGET kinetune::solvers_${adapter})
    target_link_libraries(linear_tuning_test PRIVATE kinetune::solvers_${adapter})
  endif()
endforeach()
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

# An Ipopt run does not depend on where malloc puts its vectors (deterministic_blas.cc): the
# same design under four heap layouts forced by an LD_PRELOAD allocator. Not in sanitizer
# builds, whose runtime owns malloc.
if(TARGET kinetune AND TARGET kinetune::solvers_ipopt AND NOT KINETUNE_SANITIZER)
  enable_language(C)  # the allocator is C: it replaces malloc and must not see operator new
  add_library(kinetune_offset_malloc MODULE layout/offset_malloc.c)
  set_target_properties(kinetune_offset_malloc PROPERTIES PREFIX "" OUTPUT_NAME offset_malloc)
  add_test(NAME IpoptLayout.SameDesignUnderEveryHeapLayout
           COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                   -DPRELOAD=$<TARGET_FILE:kinetune_offset_malloc>
                   -DCONFIG=${CMAKE_CURRENT_SOURCE_DIR}/layout/ipopt-seed4-lemniscate.json
                   -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/layout
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/ipopt_layout_check.cmake)
endif()

# The shipped CFA-ABC-then-Ipopt design of the lemniscate reaches what its documentation says,
# J 0.0014925, 13.8% above the open-loop bound (validation/ERRATA.md, section 1, item 16).
# About 12 s.
if(TARGET kinetune AND TARGET kinetune::solvers_ipopt)
  add_test(NAME example.kinetune_design.paper-lemniscate-ipopt
           COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                   "-DRUN=$<TARGET_FILE:kinetune>;design;${PROJECT_SOURCE_DIR}/examples/designs/paper-lemniscate-ipopt.json;--output;${CMAKE_CURRENT_BINARY_DIR}/examples/paper-lemniscate-ipopt;--force;--quiet;--no-figures"
                   -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/examples/paper-lemniscate-ipopt
                   -DMAX_J=0.0015 -P ${PROJECT_SOURCE_DIR}/tests/common/design_check.cmake)
endif()
