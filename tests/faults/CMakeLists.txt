# Fault injection: broken numbers, files and solvers, an interrupted CLI, and replays of the
# inputs that once crashed a fuzz target (regressions/); each test asserts the documented
# behaviour (docs/errors.md). One binary; the solver-specific files join when built.
set(faults_test_sources
  file_faults_test.cc
  fuzz_replay_test.cc
  interrupt_faults_test.cc
  numeric_faults_test.cc
  usage_faults_test.cc)
if(KINETUNE_WITH_CVODE)
  list(APPEND faults_test_sources cvode_faults_test.cc)
endif()
if(TARGET kinetune::solvers_ipopt)
  list(APPEND faults_test_sources ipopt_faults_test.cc)
endif()
kinetune_add_test_binary(faults_test ${faults_test_sources})
if(TARGET kinetune::solvers_ipopt)
  target_link_libraries(faults_test PRIVATE kinetune::solvers_ipopt)
endif()
target_compile_definitions(faults_test PRIVATE
  KINETUNE_FAULTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  KINETUNE_FUZZ_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus")
