# libFuzzer targets (clang only; configured with -DKINETUNE_FUZZ=ON by scripts/fuzz, which also
# compiles the libraries with -fsanitize=fuzzer-no-link,address,undefined for coverage).
# Each target's committed seed inputs are in corpus/<target>/; inputs that once crashed are
# replayed as regression tests by tests/faults (regressions/).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "KINETUNE_FUZZ=ON needs clang (libFuzzer); configure with "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()

set(kinetune_fuzz_targets case_config design_config study_config weights csv_trajectory)
foreach(target ${kinetune_fuzz_targets})
  add_executable(fuzz_${target} ${target}_fuzz.cc)
  target_link_libraries(fuzz_${target} PRIVATE kinetune::toolbox kinetune_warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(kinetune_fuzzers)
foreach(target ${kinetune_fuzz_targets})
  add_dependencies(kinetune_fuzzers fuzz_${target})
endforeach()
