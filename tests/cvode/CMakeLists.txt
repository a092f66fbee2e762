# Tests of the CVODE integrator. Built only with SUNDIALS.
if(NOT KINETUNE_WITH_CVODE)
  message(STATUS "kinetune: KINETUNE_WITH_CVODE is OFF; the cvode tests are not built")
  return()
endif()

set(cvode_test_sources cvode_integrator_test.cc cvode_closed_loop_test.cc cvode_sensitivity_test.cc
                       cvode_tracking_gradient_test.cc)
if(KINETUNE_WITH_CERES)
  # The gradient through ceres::Jet scalars (models/cvode_jet_integrator.h) needs Ceres' headers.
  list(APPEND cvode_test_sources cvode_gradient_test.cc)
endif()
kinetune_add_test_binary(cvode_test ${cvode_test_sources})
if(KINETUNE_WITH_CERES)
  target_link_libraries(cvode_test PRIVATE Ceres::ceres)
endif()
# The callbacks' mathematics (models/src/cvode_unicycle.h) is checked directly.
target_include_directories(cvode_test PRIVATE ${PROJECT_SOURCE_DIR}/models/src)

# Its own binary: it replaces malloc to count the allocations SUNDIALS (C) would make. Not in
# sanitizer builds (scripts/sanitize sets KINETUNE_SANITIZER): their runtime owns malloc.
if(NOT KINETUNE_SANITIZER)
  kinetune_add_test_binary(cvode_allocation_test cvode_allocation_test.cc)
endif()

# "Design on cvode": the shipped example designs whose case runs on the continuous robot with a
# gradient solver (exact continuous-time derivatives), end to end through `kinetune design` on a
# tiny budget. They need the CLI and the gradient adapters it links.
if(TARGET kinetune AND TARGET kinetune::solvers_ceres AND TARGET kinetune::solvers_ipopt)
  foreach(design paper-circle-cvode-ceres paper-circle-cvode-ipopt paper-lemniscate-cvode-ceres)
    add_test(NAME example.kinetune_design.${design}
             COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                     "-DRUN=$<TARGET_FILE:kinetune>;design;${PROJECT_SOURCE_DIR}/examples/designs/${design}.json;--output;${CMAKE_CURRENT_BINARY_DIR}/smoke/${design};--force;--budget;300;--quiet;--no-figures"
                     -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/smoke/${design} -DINTEGRATOR=cvode
                     -DNO_WORSE=ON -P ${PROJECT_SOURCE_DIR}/tests/common/design_check.cmake)
  endforeach()
endif()
