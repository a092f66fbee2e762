# Tests of the CVODE integrator (issue 5). Built only with SUNDIALS.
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

# Its own binary: it replaces malloc to count the allocations SUNDIALS (C) would make.
kinetune_add_test_binary(cvode_allocation_test cvode_allocation_test.cc)
