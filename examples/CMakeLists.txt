# Example programs users copy; each is also a ctest smoke test so it cannot rot.
foreach(example design_paper_case compare_solvers)
  add_executable(${example} ${example}.cc)
  target_link_libraries(${example} PRIVATE kinetune::toolbox kinetune_warnings)
  # The optional solvers register themselves when linked.
  foreach(adapter ceres ipopt pagmo)
    if(TARGET kinetune::solvers_${adapter})
      target_link_libraries(${example} PRIVATE kinetune::solvers_${adapter})
    endif()
  endforeach()
endforeach()

if(BUILD_TESTING)
  # Smoke tests on a tiny budget: run the program (or `kinetune design`), then check that the
  # output folder is complete and that `kinetune evaluate` reproduces the recorded J exactly.
  set(smoke ${PROJECT_SOURCE_DIR}/tests/common/design_check.cmake)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  foreach(which circle lemniscate)
    add_test(NAME example.design_paper_case.${which}
             COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                     "-DRUN=$<TARGET_FILE:design_paper_case>;${which};${out}/paper-${which};300"
                     -DOUTPUT=${out}/paper-${which} -DEVALUATIONS=300 -P ${smoke})
  endforeach()
  add_test(NAME example.compare_solvers COMMAND compare_solvers 300 1)
  set_tests_properties(example.compare_solvers PROPERTIES
                       PASS_REGULAR_EXPRESSION "cfa_abc +paper .*cfa_abc +kinetune")
  foreach(design paper-circle paper-lemniscate paper-circle-kinetune paper-lemniscate-kinetune)
    add_test(NAME example.kinetune_design.${design}
             COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                     "-DRUN=$<TARGET_FILE:kinetune>;design;${CMAKE_CURRENT_SOURCE_DIR}/designs/${design}.json;--output;${out}/${design};--force;--budget;300;--quiet"
                     -DOUTPUT=${out}/${design} -DEVALUATIONS=300 -P ${smoke})
  endforeach()
  # The linear state-feedback law (K s + b over ex, ey, eth, v_ref, w_ref; twist output), the
  # whole shipped design: J 0.00189824, 4.4% above the circle's open-loop bound (about 1 s).
  if(TARGET kinetune::solvers_ceres)
    add_test(NAME example.kinetune_design.paper-circle-linear
             COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                     "-DRUN=$<TARGET_FILE:kinetune>;design;${CMAKE_CURRENT_SOURCE_DIR}/designs/paper-circle-linear.json;--output;${out}/paper-circle-linear;--force;--quiet;--no-figures"
                     -DOUTPUT=${out}/paper-circle-linear -DMAX_J=0.0019 -P ${smoke})
  endif()
endif()
