# Tests of kinetune::solvers (no robots).
include(GoogleTest)

add_executable(kinetune_solvers_tests
  abc_speculation_test.cc
  abc_test.cc
  benchmarks_test.cc
  budget_test.cc
  cfa_abc_test.cc
  conformance_test.cc
  evaluation_test.cc
  firefly_test.cc
  options_test.cc
  random_test.cc
  solver_plugins_test.cc
)
target_link_libraries(kinetune_solvers_tests PRIVATE GTest::gtest_main kinetune::solvers
                      $<BUILD_INTERFACE:kinetune_warnings>)
gtest_discover_tests(kinetune_solvers_tests
  TEST_PREFIX "solvers."
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS solvers)
