# Tests of the CVODE integrator (issue 5). Built only with SUNDIALS.
if(NOT KINETUNE_WITH_CVODE)
  message(STATUS "kinetune: KINETUNE_WITH_CVODE is OFF; the cvode tests are not built")
  return()
endif()

kinetune_add_test_binary(cvode_test cvode_integrator_test.cc cvode_closed_loop_test.cc)
# The callbacks' mathematics (models/src/cvode_unicycle.h) is checked directly.
target_include_directories(cvode_test PRIVATE ${PROJECT_SOURCE_DIR}/models/src)

# Its own binary: it replaces malloc to count the allocations SUNDIALS (C) would make.
kinetune_add_test_binary(cvode_allocation_test cvode_allocation_test.cc)
